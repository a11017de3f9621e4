#include <cmath>

#include "ecs/world.hpp"

namespace densus {

void Particles::resize(std::size_t n) {
  pos.resize(n);
  vel.resize(n);
  omega.resize(n);
  force.resize(n);
  torque.resize(n);
  radius.resize(n);
  mass.resize(n);
  inertia.resize(n);
  id.resize(n);
  body.resize(n);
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
  spring.resize(n);
  normal.resize(n);
  branch.resize(n);
  gap.resize(n);
  f_contact.resize(n);
  t_contact_i.resize(n);
  t_contact_j.resize(n);
  contact.resize(n);
  if (lubricated) {
    edge.resize(n);
    lub_fn.resize(n);
    f_lub_normal.resize(n);
    f_lub_shear.resize(n);
    t_lub_i.resize(n);
    t_lub_j.resize(n);
    lub_coef.resize(4 * n);
    lub_rate.resize(n);
  }
}

void WallContacts::resize(std::size_t n) {
  for (int w = 0; w < 2; ++w) {
    spring[w].assign(n, {});
    force[w].assign(n, {});
    torque[w].assign(n, {});
    gap[w].assign(n, 0);
  }
}

void rebuild_pairs(Pairs& pairs, std::vector<uint32_t>&& ni, std::vector<uint32_t>&& nj) {
  Pairs next;
  next.lubricated = pairs.lubricated;
  next.resize(ni.size());
  // Both lists are sorted by (i, j): a two-pointer merge carries the persisting state over.
  std::size_t o = 0;
  for (std::size_t p = 0; p < ni.size(); ++p) {
    next.i[p] = ni[p];
    next.j[p] = nj[p];
    while (o < pairs.size() && (pairs.i[o] < ni[p] || (pairs.i[o] == ni[p] && pairs.j[o] < nj[p]))) ++o;
    if (o < pairs.size() && pairs.i[o] == ni[p] && pairs.j[o] == nj[p]) {
      next.spring[p] = pairs.spring[o];
      next.normal[p] = pairs.normal[o];
      next.contact[p] = pairs.contact[o];
      next.gap[p] = pairs.gap[o];
      next.branch[p] = pairs.branch[o];
      next.f_contact[p] = pairs.f_contact[o];
      next.t_contact_i[p] = pairs.t_contact_i[o];
      next.t_contact_j[p] = pairs.t_contact_j[o];
      if (pairs.lubricated) {
        next.lub_fn[p] = pairs.lub_fn[o];
        next.f_lub_normal[p] = pairs.f_lub_normal[o];
        next.f_lub_shear[p] = pairs.f_lub_shear[o];
        next.t_lub_i[p] = pairs.t_lub_i[o];
        next.t_lub_j[p] = pairs.t_lub_j[o];
      }
    }
  }
  pairs = std::move(next);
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
