#include "kernels/reorder.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace densus {
namespace {

// Spread the low 21 bits of v so that bit k lands at bit 3k.
inline uint64_t spread3(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

inline uint64_t cell_index(double u, double cell) {
  const double c = std::floor(u / cell);
  return c <= 0 ? 0 : uint64_t(std::min(c, double(0x1fffff)));
}

// Hilbert index of a cell (Skilling, "Programming the Hilbert curve", AIP Conf. Proc. 707 (2004) 381): the
// cell's coordinates turned into the "transposed" index by his AxestoTranspose (Gray code undone level by level),
// whose bits, interleaved from the top, are the index along the curve.
inline uint64_t hilbert_index(uint32_t x, uint32_t y, uint32_t z, int bits) {
  uint32_t X[3] = {x, y, z};
  const uint32_t M = 1u << (bits - 1);
  for (uint32_t Q = M; Q > 1; Q >>= 1) {
    const uint32_t P = Q - 1;
    for (int i = 0; i < 3; ++i)
      if (X[i] & Q) {
        X[0] ^= P;
      } else {
        const uint32_t t = (X[0] ^ X[i]) & P;
        X[0] ^= t;
        X[i] ^= t;
      }
  }
  for (int i = 1; i < 3; ++i) X[i] ^= X[i - 1];
  uint32_t t = 0;
  for (uint32_t Q = M; Q > 1; Q >>= 1)
    if (X[2] & Q) t ^= Q - 1;
  for (int i = 0; i < 3; ++i) X[i] ^= t;
  return spread3(X[0]) << 2 | spread3(X[1]) << 1 | spread3(X[2]);
}

}  // namespace

std::vector<uint64_t> hilbert_keys(const Box& box, std::span<const Vec3> pos, double y0, double cell) {
  std::vector<uint64_t> key(pos.size());
  std::vector<uint32_t> c(3 * pos.size());
  uint32_t top = 1;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const Vec3 w = box.wrap(pos[k]);
    c[3 * k] = uint32_t(cell_index(w.x, cell));
    c[3 * k + 1] = uint32_t(cell_index(w.y - y0, cell));
    c[3 * k + 2] = uint32_t(cell_index(w.z, cell));
    top = std::max({top, c[3 * k], c[3 * k + 1], c[3 * k + 2]});
  }
  int bits = 1;  // the smallest cube of 2^bits cells holding the grid
  while (bits < 21 && (top >> bits) != 0) ++bits;
  for (std::size_t k = 0; k < pos.size(); ++k) key[k] = hilbert_index(c[3 * k], c[3 * k + 1], c[3 * k + 2], bits);
  return key;
}

std::vector<uint64_t> morton_keys(const Box& box, std::span<const Vec3> pos, double y0, double cell) {
  std::vector<uint64_t> key(pos.size());
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const Vec3 w = box.wrap(pos[k]);
    key[k] = spread3(cell_index(w.x, cell)) | spread3(cell_index(w.y - y0, cell)) << 1 |
             spread3(cell_index(w.z, cell)) << 2;
  }
  return key;
}

std::vector<uint32_t> sort_order(std::span<const uint64_t> keys) {
  std::vector<uint32_t> order(keys.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return keys[a] < keys[b]; });
  return order;
}

std::vector<uint32_t> morton_order(const Box& box, std::span<const Vec3> pos, double cell) {
  double y0 = 1e300;
  for (const Vec3& p : pos) y0 = std::min(y0, p.y);
  return sort_order(morton_keys(box, pos, y0, cell));
}

std::vector<uint32_t> hilbert_order(const Box& box, std::span<const Vec3> pos, double cell) {
  double y0 = 1e300;
  for (const Vec3& p : pos) y0 = std::min(y0, p.y);
  return sort_order(hilbert_keys(box, pos, y0, cell));
}

std::vector<uint32_t> inverse_order(std::span<const uint32_t> order) {
  std::vector<uint32_t> rank(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = uint32_t(k);
  return rank;
}

}  // namespace densus
