// The cell-list search finds exactly the brute-force pair set on random packings.
#include <gtest/gtest.h>

#include "kernels/cell_list.hpp"
#include "kernels/packing.hpp"

using namespace densus;

TEST(Neighbours, CellListEqualsBruteForce) {
  for (uint64_t seed : {1, 2, 3}) {
    const Box box{1.0 + 0.1 * seed, 0.8};
    const std::size_t n = 3000;
    const auto radii = random_radii(seed, n, 0.01, 0.03);
    SplitMix64 rng(seed + 100);
    std::vector<Vec3> pos(n);
    for (auto& p : pos) p = {box.Lx * rng.uniform(), 0.5 * rng.uniform(), box.Lz * rng.uniform()};
    for (double skin : {0.0, 0.005}) {
      const auto a = find_pairs_cells(box, pos, radii, 1.0175, skin);
      const auto b = find_pairs_brute(box, pos, radii, 1.0175, skin);
      ASSERT_GT(b.i.size(), 100u);
      ASSERT_EQ(a.i, b.i) << "seed " << seed;
      ASSERT_EQ(a.j, b.j) << "seed " << seed;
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
  const auto b = find_pairs_brute(tiny, p2, r2, 1.2, 0.01);
  EXPECT_EQ(a.i, b.i);
  EXPECT_EQ(a.j, b.j);
}
