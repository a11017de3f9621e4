// Neighbour search: cell lists over the bi-periodic box (periodic x, z; bounded y), O(N).
// A pair (i < j) is a candidate while |x_j - x_i| < (a_i + a_j) * range_factor + skin.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/world.hpp"

namespace densus {

struct PairCandidates {
  std::vector<uint32_t> i, j;  // sorted by (i, j)
};

PairCandidates find_pairs_cells(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                double range_factor, double skin);
// Reference O(N^2) search (tests, tiny boxes).
PairCandidates find_pairs_brute(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                                double range_factor, double skin);
// Chooses the cell list when the box holds at least 3 cells per periodic axis.
PairCandidates find_pairs(const Box& box, std::span<const Vec3> pos, std::span<const double> radius,
                          double range_factor, double skin);

// Largest displacement since the reference positions (minimum image), for the Verlet skin test.
double max_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref);

// Largest displacement since the reference positions once the affine shear displacement
// strain * (y_ref - y_mid) along x is removed (free spheres; glued ones move affinely by construction).
double max_nonaffine_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref,
                                  double y_bottom, double y_top, double strain);

}  // namespace densus
