// Space-filling-curve order (kernels/reorder.hpp): a permutation that keeps space order, brings
// neighbours close in memory, and reorders component arrays consistently.
#include <gtest/gtest.h>

#include <algorithm>

#include "kernels/cell_list.hpp"
#include "kernels/packing.hpp"
#include "kernels/reorder.hpp"

using namespace densus;

namespace {
// 4000 random points (overlapping spheres) in a 1.2 x 0.6 x 0.9 box, in random order
const Box box{1.2, 0.9};
constexpr std::size_t n = 4000;
std::vector<Vec3> random_points() {
  SplitMix64 rng(8);
  std::vector<Vec3> pos(n);
  for (auto& p : pos) p = {box.Lx * rng.uniform(), 0.6 * rng.uniform(), box.Lz * rng.uniform()};
  return pos;
}
}  // namespace

TEST(Reorder, MortonOrderIsAPermutationThatKeepsNeighboursClose) {
  const auto radius = random_radii(7, n, 0.01, 0.03);
  const std::vector<Vec3> pos = random_points();
  const auto order = morton_order(box, pos, 0.04);
  const auto rank = inverse_order(order);
  std::vector<uint32_t> seen(order.begin(), order.end());
  std::sort(seen.begin(), seen.end());
  for (std::size_t k = 0; k < n; ++k) {
    ASSERT_EQ(seen[k], k) << "not a permutation";
    ASSERT_EQ(order[rank[k]], k);
  }
  // Keys never decrease along the order.
  double y0 = 1e300;
  for (const Vec3& p : pos) y0 = std::min(y0, p.y);
  const auto key = morton_keys(box, pos, y0, 0.04);
  for (std::size_t k = 1; k < n; ++k) ASSERT_LE(key[order[k - 1]], key[order[k]]);
  // The same pairs, with indices much closer in memory: the median j - i of the neighbour pairs
  // drops from ~n/3 (random order) to a small fraction of it (the mean is set by the few pairs that
  // straddle a high-level cell boundary or the periodic seam, which no curve avoids).
  std::vector<Vec3> p2(n);
  std::vector<double> r2(n);
  apply_order<Vec3>(order, pos, p2);
  apply_order<double>(order, radius, r2);
  const auto a = find_pairs(box, pos, radius, 1.0, 0.0), b = find_pairs(box, p2, r2, 1.0, 0.0);
  ASSERT_EQ(a.i.size(), b.i.size());
  ASSERT_GT(a.i.size(), 1000u);
  std::vector<uint32_t> span_a, span_b;
  for (std::size_t q = 0; q < a.i.size(); ++q) {
    span_a.push_back(a.j[q] - a.i[q]);
    span_b.push_back(b.j[q] - b.i[q]);
    // pair (i, j) of the reordered list is the pair (order[i], order[j]) of the original one
    const uint32_t oi = order[b.i[q]], oj = order[b.j[q]];
    ASSERT_EQ(norm2(box.min_image(pos[oj] - pos[oi])), norm2(box.min_image(p2[b.j[q]] - p2[b.i[q]])));
  }
  auto median = [](std::vector<uint32_t> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return double(v[v.size() / 2]);
  };
  EXPECT_GT(median(span_a), 0.2 * n);
  EXPECT_LT(median(span_b), 0.02 * median(span_a)) << median(span_b) << " vs " << median(span_a);
  std::vector<double> r3 = radius;
  reorder<double>(order, r3);
  EXPECT_EQ(r3, r2);
}

// The Hilbert curve over a full cube of 2^3 x 2^3 x 2^3 cells: each cell once, and each step along the curve to a
// face neighbour (Morton jumps); on a packing, a permutation with neighbours as close as Morton's.
TEST(Reorder, HilbertCurveStepsToFaceNeighbours) {
  const Box cube{8.0, 8.0};
  std::vector<Vec3> cells;
  for (int x = 0; x < 8; ++x)
    for (int y = 0; y < 8; ++y)
      for (int z = 0; z < 8; ++z) cells.push_back({x + 0.5, y + 0.5, z + 0.5});
  const auto key = hilbert_keys(cube, cells, 0.0, 1.0);
  std::vector<uint64_t> sorted = key;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < sorted.size(); ++k) ASSERT_EQ(sorted[k], k) << "not a bijection onto [0, 512)";
  const auto order = sort_order(key);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const Vec3 d = cells[order[k]] - cells[order[k - 1]];
    ASSERT_EQ(std::abs(d.x) + std::abs(d.y) + std::abs(d.z), 1.0) << "step " << k;
  }
  // a packing: the same pairs, indices as close as along the Morton curve
  const auto radius = random_radii(7, n, 0.01, 0.03);
  const std::vector<Vec3> pos = random_points();
  auto median_span = [&](const std::vector<uint32_t>& ord) {
    std::vector<Vec3> p2(n);
    std::vector<double> r2(n);
    apply_order<Vec3>(ord, pos, p2);
    apply_order<double>(ord, radius, r2);
    const auto b = find_pairs(box, p2, r2, 1.0, 0.0);
    std::vector<uint32_t> span;
    for (std::size_t q = 0; q < b.i.size(); ++q) span.push_back(b.j[q] - b.i[q]);
    std::nth_element(span.begin(), span.begin() + span.size() / 2, span.end());
    return double(span[span.size() / 2]);
  };
  const auto h = hilbert_order(box, pos, 0.04);
  std::vector<uint32_t> seen(h.begin(), h.end());
  std::sort(seen.begin(), seen.end());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(seen[k], k);
  EXPECT_LT(median_span(h), 1.5 * median_span(morton_order(box, pos, 0.04)));
}
