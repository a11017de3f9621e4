#include "ecs/particle_order.hpp"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <type_traits>

#include "kernels/reorder.hpp"

namespace densus {
namespace {

// Through a copy and back into the same storage: a component's buffer never moves once sized, so a view of
// it (the Python module's arrays, tools/python/densus_module.cpp) stays valid across the reorders.
template <class T>
void permute(std::span<const uint32_t> order, std::vector<T>& v) {
  if (v.size() != order.size()) return;
  const std::vector<T> old(v);
  apply_order<T>(order, old, v);
}

// What a pair field becomes when the pair's ends are exchanged (i <-> j). Vectors stored "on i"
// change sign (exact), the torque on i and on j trade places, scalars stay. Only the fields carried
// across a rebuild (`keep`) matter; a new kept field must be named here (checked at run time).
enum class Swap { same, negate, partner };
struct SwapRule {
  std::string_view name, partner;
  Swap rule;
};
constexpr SwapRule swap_rules[] = {
    {"spring", "", Swap::negate},        {"branch", "", Swap::negate},
    {"gap", "", Swap::same},
    {"f_contact", "", Swap::negate},     {"t_contact_i", "t_contact_j", Swap::partner},
    {"t_contact_j", "t_contact_i", Swap::partner}, {"contact", "", Swap::same},
    {"lub_fn", "", Swap::same},          {"f_lub_normal", "", Swap::negate},
    {"f_lub_shear", "", Swap::negate},   {"t_lub_i", "t_lub_j", Swap::partner},
    {"t_lub_j", "t_lub_i", Swap::partner},
};

// A kept scalar without a rule stays (a gap, a flag, a film force: symmetric in the ends); a kept vector
// must be named, since "on i" vectors change sign and torques change partner.
template <class T>
Swap rule_of(const PairFieldInfo& f) {
  for (const SwapRule& r : swap_rules)
    if (r.name == f.name) return r.rule;
  if constexpr (!std::is_same_v<T, Vec3>) return Swap::same;
  throw std::logic_error(std::string("reorder_world: no end-swap rule for the kept pair field ") + f.name +
                         " (ecs/particle_order.cpp)");
}

template <class T>
T negated(const T& v) {
  if constexpr (std::is_same_v<T, Vec3>)
    return Vec3{-v.x, -v.y, -v.z};
  else
    return -v;
}

void remap_pairs(Pairs& q, std::span<const uint32_t> rank) {
  const std::size_t n = q.size();
  std::vector<uint8_t> swapped(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    uint32_t a = rank[q.i[k]], b = rank[q.j[k]];
    if (a > b) {
      std::swap(a, b);
      swapped[k] = 1;
    }
    q.i[k] = a;
    q.j[k] = b;
  }
  // The kept fields turned to the new i; the partner rule reads the other field's old value, so the
  // torque pairs are exchanged once, from the field named first.
  q.for_each_field([&](const PairFieldInfo& f, auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (!f.keep) return;
    if (rule_of<T>(f) != Swap::negate || v.size() != n * std::size_t(f.width)) return;
    for (std::size_t k = 0; k < n; ++k)
      if (swapped[k])
        for (int c = 0; c < f.width; ++c) v[f.width * k + c] = negated(v[f.width * k + c]);
  });
  auto exchange = [&](std::vector<Vec3>& a, std::vector<Vec3>& b) {
    if (a.size() != n || b.size() != n) return;
    for (std::size_t k = 0; k < n; ++k)
      if (swapped[k]) std::swap(a[k], b[k]);
  };
  exchange(q.t_contact_i, q.t_contact_j);
  exchange(q.t_lub_i, q.t_lub_j);
  // Sorted by (i, j) again, with every field (rebuild_pairs merges two sorted lists): counted by i, then each
  // i's few pairs by j (a comparison sort of the whole table was as costly as the pair search itself).
  std::vector<uint32_t> perm(n), offset(rank.size() + 1, 0);
  for (std::size_t k = 0; k < n; ++k) ++offset[q.i[k] + 1];
  for (std::size_t a = 0; a < rank.size(); ++a) offset[a + 1] += offset[a];
  {
    std::vector<uint32_t> fill(offset.begin(), offset.end() - 1);
    for (std::size_t k = 0; k < n; ++k) perm[fill[q.i[k]]++] = uint32_t(k);
  }
  for (std::size_t a = 0; a < rank.size(); ++a)
    std::sort(perm.begin() + offset[a], perm.begin() + offset[a + 1], [&](uint32_t x, uint32_t y) { return q.j[x] < q.j[y]; });
  reorder<uint32_t>(perm, q.i);
  reorder<uint32_t>(perm, q.j);
  q.for_each_field([&](const PairFieldInfo& f, auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (v.size() != n * std::size_t(f.width)) return;
    std::vector<T> tmp(v.size());
    for (std::size_t k = 0; k < n; ++k)
      for (int c = 0; c < f.width; ++c) tmp[f.width * k + c] = v[f.width * perm[k] + c];
    v.swap(tmp);
  });
}

}  // namespace

std::vector<uint32_t> space_order(const Box& box, std::span<const Vec3> pos, double cell) {
  std::vector<uint32_t> order =
      space_curve == SpaceCurve::hilbert ? hilbert_order(box, pos, cell) : morton_order(box, pos, cell);
  for (std::size_t k = 0; k < order.size(); ++k)
    if (order[k] != k) return order;
  return {};
}

void reorder_world(ReorderView v, std::span<const uint32_t> order) {
  v.get<key::particle_table>().for_each_field([&](const ParticleFieldInfo&, auto& f) { permute(order, f); });
  WallContacts& walls = v.get<key::wall_table>();
  for (int s = 0; s < 2; ++s) {
    permute(order, walls.spring[s]);
    permute(order, walls.force[s]);
    permute(order, walls.torque[s]);
    permute(order, walls.gap[s]);
  }
  permute(order, v.get<key::neighbour_reference>().pos);
  permute(order, v.get<key::particles::lub_rate>());
  permute(order, v.get<key::particles::f_fluid>());
  permute(order, v.get<key::fluid::network>().build_pos);
  permute(order, v.get<key::fluid::next_network>().pos);
  remap_pairs(v.get<key::pair_table>(), inverse_order(order));
}

std::vector<uint32_t> id_order(std::span<const int64_t> id) {
  if (std::is_sorted(id.begin(), id.end())) return {};
  std::vector<uint32_t> perm(id.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::stable_sort(perm.begin(), perm.end(), [&](uint32_t a, uint32_t b) { return id[a] < id[b]; });
  return perm;
}

}  // namespace densus
