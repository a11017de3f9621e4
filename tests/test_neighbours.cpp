// The cell-list search (and the library's brute force) find exactly the pair set of an independent
// O(N^2) reference written here, on random packings.
#include <gtest/gtest.h>

#include <cmath>

#include "kernels/cell_list.hpp"
#include "kernels/packing.hpp"

using namespace densus;

namespace {
// Reference: every pair i < j, minimum image by rounding (not Box::image), in (i, j) order.
PairCandidates reference_pairs(double Lx, double Lz, const std::vector<Vec3>& pos, const std::vector<double>& radius,
                               double range, double skin) {
  PairCandidates out;
  for (std::size_t a = 0; a < pos.size(); ++a)
    for (std::size_t b = a + 1; b < pos.size(); ++b) {
      double dx = pos[b].x - pos[a].x, dy = pos[b].y - pos[a].y, dz = pos[b].z - pos[a].z;
      dx -= Lx * std::round(dx / Lx);
      dz -= Lz * std::round(dz / Lz);
      const double reach = (radius[a] + radius[b]) * range + skin;
      if (std::sqrt(dx * dx + dy * dy + dz * dz) < reach) {
        out.i.push_back(uint32_t(a));
        out.j.push_back(uint32_t(b));
      }
    }
  return out;
}
}  // namespace

TEST(Neighbours, CellListAndBruteForceEqualAnIndependentReference) {
  // seed 4: 3 cells along x and z (the half stencil's smallest periodic grid)
  for (uint64_t seed : {1, 2, 3, 4}) {
    const Box box = seed < 4 ? Box{1.0 + 0.1 * seed, 0.8} : Box{0.2, 0.26};
    const std::size_t n = 3000;
    const auto radii = random_radii(seed, n, 0.01, 0.03);
    SplitMix64 rng(seed + 100);
    std::vector<Vec3> pos(n);
    for (auto& p : pos) p = {box.Lx * rng.uniform(), 0.5 * rng.uniform(), box.Lz * rng.uniform()};
    for (double skin : {0.0, 0.005}) {
      const auto a = find_pairs_cells(box, pos, radii, 1.0175, skin);
      const auto b = find_pairs_brute(box, pos, radii, 1.0175, skin);
      const auto r = reference_pairs(box.Lx, box.Lz, pos, radii, 1.0175, skin);
      ASSERT_GT(r.i.size(), 100u);
      ASSERT_EQ(a.i, r.i) << "seed " << seed;
      ASSERT_EQ(a.j, r.j) << "seed " << seed;
      ASSERT_EQ(b.i, r.i) << "seed " << seed;
      ASSERT_EQ(b.j, r.j) << "seed " << seed;
    }
  }
}

TEST(Neighbours, NonOverlappingLoosePackingAndSmallBoxes) {
  const auto radii = random_radii(5, 800, 0.015, 0.035);
  const Box box{0.4, 0.4};
  const auto pos = random_loose_packing(5, radii, box, 0.0, 1.0);
  for (std::size_t a = 0; a < pos.size(); ++a)
    for (std::size_t b = a + 1; b < pos.size(); ++b)
      ASSERT_GE(norm(box.min_image(pos[b] - pos[a])), radii[a] + radii[b]);
  // Dispatch: a box too small for 3 cells per axis falls back to brute force and still agrees.
  const Box tiny{0.15, 0.15};
  std::vector<Vec3> p2;
  std::vector<double> r2;
  for (std::size_t k = 0; k < 200; ++k) {
    p2.push_back(tiny.wrap(pos[k]));
    r2.push_back(radii[k]);
  }
  const auto a = find_pairs(tiny, p2, r2, 1.2, 0.01);
  const auto b = reference_pairs(tiny.Lx, tiny.Lz, p2, r2, 1.2, 0.01);
  ASSERT_GT(b.i.size(), 10u);
  EXPECT_EQ(a.i, b.i);
  EXPECT_EQ(a.j, b.j);
}

// The affine motion (shear along x, the plates' normal motion along y) is removed exactly: spheres moved by
// it alone show no displacement, one sphere moved on top of it shows its own.
TEST(Neighbours, NonAffineDisplacementRemovesShearAndNormalMotion) {
  const Box box{0.5, 0.4};
  SplitMix64 rng(7);
  std::vector<Vec3> ref(500), pos(500);
  AffineMotion a;
  a.strain = 0.02;
  a.y_mid = 0.3;
  a.dy0 = 0.001;
  a.eps = -0.03;
  a.y0 = 0.01;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    ref[k] = {box.Lx * rng.uniform(), 0.01 + 0.6 * rng.uniform(), box.Lz * rng.uniform()};
    pos[k] = box.wrap({ref[k].x + a.strain * (ref[k].y - a.y_mid), ref[k].y + a.dy0 + a.eps * (ref[k].y - a.y0),
                       ref[k].z});
  }
  EXPECT_LT(max_nonaffine_displacement(box, pos, ref, a), 1e-12);
  pos[123].z += 0.004;
  pos[321].y -= 0.003;
  EXPECT_NEAR(max_nonaffine_displacement(box, pos, ref, a), 0.004, 1e-12);
  AffineMotion shear_only = a;
  shear_only.eps = shear_only.dy0 = 0;  // the normal motion left in: the top spheres' whole displacement
  EXPECT_GT(max_nonaffine_displacement(box, pos, ref, shear_only), 0.01);
}
