// Particle order along a space-filling curve, so that particles close in space are close in memory:
// the pair loops then read their two particles' positions, velocities and spins from a few cache
// lines that neighbouring pairs share, instead of from anywhere in the arrays (at N = 64000 the
// particle arrays, 5 MB, no longer fit in L2). Morton (Z-order) keys of the cells of a grid over the
// box (Warren & Salmon 1993; the usual choice of MD codes, e.g. LAMMPS atom_modify sort). The caller
// reorders every per-particle component with the same permutation and remaps the pair indices
// (a neighbour rebuild right after a reorder needs no remapping: it lists pairs anew).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/components/box.hpp"

namespace densus {

// Morton key of each particle's cell, cells of size `cell` from y = y0 (21 bits per axis).
std::vector<uint64_t> morton_keys(const Box& box, std::span<const Vec3> pos, double y0, double cell);

// Hilbert index of each particle's cell (same cells; the curve's cube is the smallest power of two holding them):
// unlike the Morton curve it never jumps, consecutive cells along it are face neighbours.
std::vector<uint64_t> hilbert_keys(const Box& box, std::span<const Vec3> pos, double y0, double cell);

// order[new] = old: the particles sorted by key, ties in their current order (stable, deterministic).
std::vector<uint32_t> sort_order(std::span<const uint64_t> keys);

// The Morton order of a packing in one call (keys on cells of size `cell`, y measured from min y).
std::vector<uint32_t> morton_order(const Box& box, std::span<const Vec3> pos, double cell);

// The Hilbert order of a packing in one call.
std::vector<uint32_t> hilbert_order(const Box& box, std::span<const Vec3> pos, double cell);

// The curve the neighbour rebuilds order the particles along (a constant of the run: tests and benchmarks set it).
enum class SpaceCurve { morton, hilbert };
inline SpaceCurve space_curve = SpaceCurve::morton;

// rank[old] = new, the inverse of order: what a pair index (i, j) becomes.
std::vector<uint32_t> inverse_order(std::span<const uint32_t> order);

// out[k] = in[order[k]].
template <class T>
void apply_order(std::span<const uint32_t> order, std::span<const T> in, std::span<T> out) {
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = in[order[k]];
}

// v reordered in place (through a scratch copy).
template <class T>
void reorder(std::span<const uint32_t> order, std::vector<T>& v) {
  std::vector<T> tmp(v.size());
  apply_order<T>(order, v, tmp);
  v.swap(tmp);
}

}  // namespace densus
