// The component tables: particle, pair and plate-contact arrays resized together, the pair table rebuilt
// with its persisting state, and the particle-to-pair CSR index.
#include <cmath>
#include <type_traits>

#include "ecs/components/pairs.hpp"
#include "ecs/components/particles.hpp"
#include "ecs/components/plates.hpp"

namespace densus {

void Particles::resize(std::size_t n) {
  for_each_field([n](const ParticleFieldInfo&, auto& v) { v.resize(n); });
}

const std::vector<ParticleFieldInfo>& particle_fields() {
  static const std::vector<ParticleFieldInfo> table = [] {
    std::vector<ParticleFieldInfo> t;
    Particles{}.for_each_field([&](const ParticleFieldInfo& f, const auto&) { t.push_back(f); });
    return t;
  }();
  return table;
}

void Particles::add(const Vec3& p, double r, double density, int64_t ident) {
  const double m = 4.0 / 3.0 * M_PI * density * r * r * r;
  pos.push_back(p);
  vel.push_back({});
  omega.push_back({});
  force.push_back({});
  torque.push_back({});
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  id.push_back(ident);
  body.push_back(uint8_t(Body::free));
}

void Pairs::resize(std::size_t n) {
  i.resize(n);
  j.resize(n);
  for_each_field([&](const PairFieldInfo& f, auto& v) {
    if (!f.lub_only || lubricated) v.resize(std::size_t(f.width) * n);
  });
}

const std::vector<PairFieldInfo>& pair_fields() {
  static const std::vector<PairFieldInfo> table = [] {
    std::vector<PairFieldInfo> t;
    Pairs().for_each_field([&](const PairFieldInfo& f, const auto&) { t.push_back(f); });
    return t;
  }();
  return table;
}

void WallContacts::resize(std::size_t n) {
  for (int w = 0; w < 2; ++w) {
    spring[w].assign(n, {});
    force[w].assign(n, {});
    torque[w].assign(n, {});
    gap[w].assign(n, 0);
    slip[w].assign(n, 0);
  }
}

void rebuild_pairs(Pairs& pairs, std::vector<uint32_t>&& ni, std::vector<uint32_t>&& nj) {
  // The new table is written into this thread's spare one, which keeps its capacity, and the old table becomes
  // the spare: once the sizes settle a rebuild takes no new pages (a fresh zero-filled table was faulted in
  // page by page at every rebuild, bench/RESULTS.md "Neighbour build and large-N order").
  static thread_local Pairs spare;
  Pairs& next = spare;
  next.lubricated = pairs.lubricated;
  next.i.resize(ni.size());
  next.j.resize(ni.size());
  next.for_each_field([&](const PairFieldInfo& f, auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (!f.lub_only || next.lubricated)
      v.assign(std::size_t(f.width) * ni.size(), T{});
    else
      v.clear();
  });
  // Both lists are sorted by (i, j): a two-pointer merge carries the persisting state over.
  std::size_t o = 0;
  for (std::size_t p = 0; p < ni.size(); ++p) {
    next.i[p] = ni[p];
    next.j[p] = nj[p];
    while (o < pairs.size() && (pairs.i[o] < ni[p] || (pairs.i[o] == ni[p] && pairs.j[o] < nj[p]))) ++o;
    if (o < pairs.size() && pairs.i[o] == ni[p] && pairs.j[o] == nj[p]) {
      // the fields declared `keep` in ecs/pair_fields.hpp
      Pairs::zip_fields(next, pairs, [o, p, &pairs](const PairFieldInfo& f, auto& to, const auto& from) {
        if (!f.keep || (f.lub_only && !pairs.lubricated)) return;
        for (int c = 0; c < f.width; ++c) to[f.width * p + c] = from[f.width * o + c];
      });
    }
  }
  std::swap(pairs, next);
}

void merge_pair_lists(std::vector<uint32_t>& ai, std::vector<uint32_t>& aj, std::span<const uint32_t> bi,
                      std::span<const uint32_t> bj, std::vector<uint8_t>& flag) {
  std::vector<uint32_t> ui, uj;
  ui.reserve(ai.size() + bi.size());
  uj.reserve(ai.size() + bi.size());
  flag.clear();
  flag.reserve(ai.size() + bi.size());
  std::size_t a = 0, b = 0;
  auto less = [](uint32_t i1, uint32_t j1, uint32_t i2, uint32_t j2) { return i1 < i2 || (i1 == i2 && j1 < j2); };
  while (a < ai.size() || b < bi.size()) {
    if (b == bi.size() || (a < ai.size() && less(ai[a], aj[a], bi[b], bj[b]))) {
      ui.push_back(ai[a]);
      uj.push_back(aj[a]);
      flag.push_back(0);
      ++a;
    } else if (a == ai.size() || less(bi[b], bj[b], ai[a], aj[a])) {
      ui.push_back(bi[b]);
      uj.push_back(bj[b]);
      flag.push_back(1);
      ++b;
    } else {
      ui.push_back(ai[a]);
      uj.push_back(aj[a]);
      flag.push_back(1);
      ++a;
      ++b;
    }
  }
  ai = std::move(ui);
  aj = std::move(uj);
}

void PairIndex::build(std::span<const uint32_t> pi, std::span<const uint32_t> pj, std::size_t n) {
  offsets.assign(n + 1, 0);
  for (std::size_t p = 0; p < pi.size(); ++p) {
    ++offsets[pi[p] + 1];
    ++offsets[pj[p] + 1];
  }
  for (std::size_t k = 0; k < n; ++k) offsets[k + 1] += offsets[k];
  entries.resize(offsets[n]);
  std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
  // Pairs are visited in their sorted order, so each particle's entries are in a fixed order:
  // the gather sums in that order whatever the thread count.
  for (std::size_t p = 0; p < pi.size(); ++p) {
    entries[fill[pi[p]]++] = uint32_t(p);
    entries[fill[pj[p]]++] = uint32_t(p);
  }
}

}  // namespace densus
