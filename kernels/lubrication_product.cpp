#include "kernels/lubrication_product.hpp"

#include <algorithm>

#include "kernels/grain.hpp"

namespace densus {
namespace {

using Lanes = LubSolverWork::Lanes;
constexpr int L = Lanes::n;
constexpr uint32_t none = ~uint32_t(0);

// Blocks per chunk of a parallel loop: the pair loops' floor in pairs, in blocks.
std::size_t block_grain(std::size_t active) { return std::max<std::size_t>(1, pair_grain_for(active) / L); }

// The law over every lane of one block, viscous_pair (kernels/lubrication.hpp) with scale 1, operation for
// operation: dv = v_j - v_i, w_i, w_j in `in` (rows 0-2, 3-5, 6-8). Compiled for three instruction sets and
// chosen at load time (GCC function multiversioning: 2, 4 or 8 lanes per instruction); the file is compiled
// without contraction into fused multiply-adds (CMakeLists.txt), so every clone gives the scalar law's bits.
// A term switched off has a zero coefficient here, so it adds a signed zero where the scalar law adds nothing.
// Sanitizer builds keep the one portable version (an ifunc resolver runs before the sanitizer's runtime is up).
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define DENSUS_LUB_CLONES
#else
#define DENSUS_LUB_CLONES [[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
DENSUS_LUB_CLONES void law_lanes(Lanes& __restrict b, const double (&__restrict in)[9][L]) {
  for (int q = 0; q < L; ++q) {
    const double nx = b.nx[q], ny = b.ny[q], nz = b.nz[q], li = b.li[q], lj = b.lj[q];
    const double dvx = in[0][q], dvy = in[1][q], dvz = in[2][q];
    const double wix = in[3][q], wiy = in[4][q], wiz = in[5][q], wjx = in[6][q], wjy = in[7][q], wjz = in[8][q];
    const double dn = dvx * nx + dvy * ny + dvz * nz;
    const double cdn = b.cn[q] * dn;
    // v_t = (I - n n) dv + n x (l_i w_i + l_j w_j)
    const double sx = wix * li + wjx * lj, sy = wiy * li + wjy * lj, sz = wiz * li + wjz * lj;
    const double vtx = (dvx - nx * dn) + (ny * sz - nz * sy);
    const double vty = (dvy - ny * dn) + (nz * sx - nx * sz);
    const double vtz = (dvz - nz * dn) + (nx * sy - ny * sx);
    const double cs = b.cs[q];
    const double fsx = vtx * cs, fsy = vty * cs, fsz = vtz * cs;
    const double mx = ny * fsz - nz * fsy, my = nz * fsx - nx * fsz, mz = nx * fsy - ny * fsx;  // n x F_s
    const double dwx = wix - wjx, dwy = wiy - wjy, dwz = wiz - wjz;
    const double dwn = dwx * nx + dwy * ny + dwz * nz;
    const double cr = -b.cr[q], ctw = -b.ct[q] * dwn;
    const double tx = (0.0 + (dwx - nx * dwn) * cr) + nx * ctw;
    const double ty = (0.0 + (dwy - ny * dwn) * cr) + ny * ctw;
    const double tz = (0.0 + (dwz - nz * dwn) * cr) + nz * ctw;
    b.out[0][q] = nx * cdn + fsx;
    b.out[1][q] = ny * cdn + fsy;
    b.out[2][q] = nz * cdn + fsz;
    b.out[3][q] = mx * li + tx;
    b.out[4][q] = my * li + ty;
    b.out[5][q] = mz * li + tz;
    b.out[6][q] = mx * lj - tx;
    b.out[7][q] = my * lj - ty;
    b.out[8][q] = mz * lj - tz;
  }
}

// Sym3 terms alpha I + beta n n' of one lane into rows d[0..5] (the order of Sym3::add in lubrication_implicit.cpp).
inline void sym_terms(double (*d)[L], int q, double alpha, double beta, double nx, double ny, double nz) {
  d[0][q] = alpha + beta * nx * nx;
  d[1][q] = alpha + beta * ny * ny;
  d[2][q] = alpha + beta * nz * nz;
  d[3][q] = beta * nx * ny;
  d[4][q] = beta * nx * nz;
  d[5][q] = beta * ny * nz;
}
DENSUS_LUB_CLONES void diagonal_lanes(Lanes& __restrict b, double s) {
  for (int q = 0; q < L; ++q) {
    const double nx = b.nx[q], ny = b.ny[q], nz = b.nz[q], cs = b.cs[q];
    sym_terms(b.diag, q, s * cs, s * (b.cn[q] - cs), nx, ny, nz);
    const double ri = cs * b.li[q] * b.li[q] + b.cr[q], rj = cs * b.lj[q] * b.lj[q] + b.cr[q];
    sym_terms(b.diag + 6, q, s * ri, s * (b.ct[q] - ri), nx, ny, nz);
    sym_terms(b.diag + 12, q, s * rj, s * (b.ct[q] - rj), nx, ny, nz);
  }
}

void carry_block(Lanes& b, double carry) {
  for (int r = 0; r < 9; ++r)
    for (int q = 0; q < L; ++q) b.applied[r][q] += b.out[r][q] * carry;
}

std::size_t blocks_of(const LubSolverWork& w) { return (w.active + L - 1) / L; }
int used_in(const LubSolverWork& w, std::size_t k) { return int(std::min<std::size_t>(L, w.active - k * L)); }

}  // namespace

void lub_lanes_clear(LubSolverWork& w, std::size_t pairs) {
  w.active = 0;
  // room for every pair: grows only when the pair list does (at rebuilds), no allocation in the step loop
  if (w.lanes.size() < (pairs + L - 1) / L) w.lanes.resize((pairs + L - 1) / L);
  w.slot.assign(pairs, none);
}

void lub_lanes_push(LubSolverWork& w, uint32_t q, uint32_t a, uint32_t b, const Vec3& n, double li, double lj,
                    double cn, double cs, double cr, double ct) {
  const std::size_t k = w.active / L;
  const int e = int(w.active % L);
  Lanes& bl = w.lanes[k];
  bl.q[e] = q, bl.a[e] = a, bl.b[e] = b;
  bl.nx[e] = n.x, bl.ny[e] = n.y, bl.nz[e] = n.z, bl.li[e] = li, bl.lj[e] = lj;
  bl.cn[e] = cn, bl.cs[e] = cs, bl.cr[e] = cr, bl.ct[e] = ct;
  w.slot[q] = uint32_t(w.active);
  ++w.active;
}

void lub_lanes_finish(LubSolverWork& w) {
  if (w.active % L == 0) return;
  Lanes& bl = w.lanes[w.active / L];
  for (int e = int(w.active % L); e < L; ++e) {  // inert lanes: a real pair's ends, zero law (never written out)
    bl.q[e] = bl.q[0], bl.a[e] = bl.a[0], bl.b[e] = bl.b[0];
    bl.nx[e] = 1, bl.ny[e] = bl.nz[e] = bl.li[e] = bl.lj[e] = 0;
    bl.cn[e] = bl.cs[e] = bl.cr[e] = bl.ct[e] = 0;
    for (int r = 0; r < 9; ++r) bl.out[r][e] = bl.applied[r][e] = 0;
  }
}

void lub_lanes_index(LubSolverWork& w, const PairIndex& index, std::span<const uint32_t> pi) {
  const std::size_t n = index.offsets.size() - 1;
  w.vis_count.resize(n);
  w.vis_entries.resize(index.entries.size());
  parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
    uint32_t out = index.offsets[k];
    for (uint32_t x = index.offsets[k]; x < index.offsets[k + 1]; ++x) {
      const uint32_t q = index.entries[x], s = w.slot[q];
      if (s != none) w.vis_entries[out++] = 2 * s + (pi[q] == k ? 0 : 1);
    }
    w.vis_count[k] = out - index.offsets[k];
  });
}

void lub_lanes_product(LubSolverWork& w, std::span<const Vec3> xv, std::span<const Vec3> xw,
                       std::span<const double> image_vx, double carry) {
  const Vec3 *v = xv.data(), *om = xw.data();
  const double* img = image_vx.empty() ? nullptr : image_vx.data();
  parallel_for_each(blocks_of(w), block_grain(w.active), [&](std::size_t k) {
    Lanes& b = w.lanes[k];
    if (carry != 0) carry_block(b, carry);
    alignas(64) double in[9][L];
    for (int e = 0; e < L; ++e) {
      const Vec3 &vi = v[b.a[e]], &vj = v[b.b[e]], &wi = om[b.a[e]], &wj = om[b.b[e]];
      // j's velocity as the pair sees it ((v_j.x + image) - v_i.x, as image_velocity then the difference)
      in[0][e] = (img ? vj.x + img[b.q[e]] : vj.x) - vi.x;
      in[1][e] = vj.y - vi.y;
      in[2][e] = vj.z - vi.z;
      in[3][e] = wi.x, in[4][e] = wi.y, in[5][e] = wi.z;
      in[6][e] = wj.x, in[7][e] = wj.y, in[8][e] = wj.z;
    }
    law_lanes(b, in);
  });
}

void lub_lanes_diagonal(LubSolverWork& w, double s) {
  parallel_for_each(blocks_of(w), block_grain(w.active), [&](std::size_t k) { diagonal_lanes(w.lanes[k], s); });
}

void lub_lanes_start_applied(LubSolverWork& w) {
  parallel_for_each(blocks_of(w), block_grain(w.active), [&](std::size_t k) {
    Lanes& b = w.lanes[k];
    for (int r = 0; r < 9; ++r) std::copy(b.out[r], b.out[r] + L, b.applied[r]);
  });
}

void lub_lanes_carry(LubSolverWork& w, double carry) {
  parallel_for_each(blocks_of(w), block_grain(w.active), [&](std::size_t k) { carry_block(w.lanes[k], carry); });
}

void lub_lanes_write_applied(const LubSolverWork& w, std::span<Vec3> f, std::span<Vec3> ti, std::span<Vec3> tj) {
  parallel_for_each(blocks_of(w), block_grain(w.active), [&](std::size_t k) {
    const Lanes& b = w.lanes[k];
    const int used = used_in(w, k);
    for (int e = 0; e < used; ++e) {
      const uint32_t q = b.q[e];
      f[q] = {b.applied[0][e], b.applied[1][e], b.applied[2][e]};
      ti[q] = {b.applied[3][e], b.applied[4][e], b.applied[5][e]};
      tj[q] = {b.applied[6][e], b.applied[7][e], b.applied[8][e]};
    }
  });
}

}  // namespace densus
