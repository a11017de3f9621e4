// Neighbour search: cell lists over the bi-periodic box (periodic x, z; bounded y), O(N).
// A pair (i < j) is a candidate while |x_j - x_i| < (a_i + a_j) * range_factor + skin.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/components/box.hpp"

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

// The affine motion of a sheared plate cell since the reference positions: x moves by
// strain * (y_ref - y_mid) (the shear), y by dy0 + eps * (y_ref - y0) (the plates' normal motion, the
// servo's breathing: the spheres between them follow it on average).
struct AffineMotion {
  double strain = 0, y_mid = 0;
  double dy0 = 0, eps = 0, y0 = 0;
};

// Largest displacement since the reference positions once the affine motion is removed (free spheres;
// glued ones move with their plate, affinely up to their small distance from it).
double max_nonaffine_displacement(const Box& box, std::span<const Vec3> pos, std::span<const Vec3> ref,
                                  const AffineMotion& affine);

}  // namespace densus
