// The matrix-free product of the implicit lubrication solve (kernels/lubrication_implicit.hpp) over the
// viscous pairs packed in structure-of-arrays blocks of 16 lanes (LubSolverWork::Lanes): per block, the
// velocities of the two ends are gathered into lanes, the pair law (viscous_pair of kernels/lubrication.hpp,
// operation for operation) runs over all lanes in one vectorised loop (SSE2, AVX2 or AVX-512 chosen at load
// time; no fused multiply-adds: the same bits on any CPU and as the scalar law), and the per-pair results are
// written in pair order for the fixed-order CSR gather. The applied forces of the solve are summed in the
// blocks too (the drag is linear: f(u- + theta x0) + theta sum_k alpha_k f(p_k)), and written to the pairs once.
#pragma once
#include <cstdint>
#include <span>

#include "kernels/lubrication.hpp"
#include "kernels/lubrication_work.hpp"

namespace densus {

// Packs pair q's normal, levers and coefficients (cn = 0 when the normal term is not in the solve) into the next
// lane; call clear with the number of pairs, push with the pairs in increasing order, then finish.
void lub_lanes_clear(LubSolverWork& w, std::size_t pairs);
void lub_lanes_push(LubSolverWork& w, uint32_t q, uint32_t a, uint32_t b, const Vec3& n, double li, double lj,
                    double cn, double cs, double cr, double ct);
void lub_lanes_finish(LubSolverWork& w);
// The spheres' viscous entries (LubSolverWork::vis_entries) from the pair index, after lub_lanes_finish.
void lub_lanes_index(LubSolverWork& w, const PairIndex& index, std::span<const uint32_t> pi);

// Entry `code` of a sphere's viscous entries: its pair's block, lane and end (true: the sphere is j).
struct LaneEntry {
  const LubSolverWork::Lanes& b;
  int e;
  bool j;
};
inline LaneEntry lane_entry(const LubSolverWork& w, uint32_t code) {
  const uint32_t s = code >> 1;
  return {w.lanes[s / LubSolverWork::Lanes::n], int(s % LubSolverWork::Lanes::n), (code & 1) != 0};
}
// -R x on sphere k from the last product: forces and torques of its viscous pairs summed in the CSR order.
inline void lub_lanes_gather(const LubSolverWork& w, const PairIndex& index, std::size_t k, Vec3& f, Vec3& t) {
  const uint32_t begin = index.offsets[k], end = begin + w.vis_count[k];
  for (uint32_t x = begin; x < end; ++x) {
    const LaneEntry r = lane_entry(w, w.vis_entries[x]);
    const Vec3 fp{r.b.out[0][r.e], r.b.out[1][r.e], r.b.out[2][r.e]};
    if (!r.j) {
      f += fp;
      t += Vec3{r.b.out[3][r.e], r.b.out[4][r.e], r.b.out[5][r.e]};
    } else {
      f -= fp;
      t += Vec3{r.b.out[6][r.e], r.b.out[7][r.e], r.b.out[8][r.e]};
    }
  }
}

// One product over the packed pairs at (xv, xw): out = the pair law (force on i, j gets the opposite; torques
// on i and j); with image_vx non-empty j's velocity is its Lees-Edwards image's (x are velocities).
// carry != 0: applied += carry out of the last product first.
void lub_lanes_product(LubSolverWork& w, std::span<const Vec3> xv, std::span<const Vec3> xw,
                       std::span<const double> image_vx, double carry);
// Each packed pair's terms of the preconditioner's diagonal blocks (Lanes::diag), s = theta dt: translation
// alpha I + beta n n' with alpha = s nu_s, beta = s (nu_n - nu_s); rotation of end e with alpha = s rho,
// beta = s (nu_t - rho), rho = nu_s l_e^2 + nu_r. Stored as xx, yy, zz (alpha + beta n n) and xy, xz, yz (beta n n),
// so that the sphere's sums in the CSR order are those of adding the pairs one by one.
void lub_lanes_diagonal(LubSolverWork& w, double s);
// applied = out (the start of the sum), or applied += carry out (carry != 0), over the packed pairs.
void lub_lanes_start_applied(LubSolverWork& w);
void lub_lanes_carry(LubSolverWork& w, double carry);
// The applied forces to the pairs' f (force on i), ti, tj.
void lub_lanes_write_applied(const LubSolverWork& w, std::span<Vec3> f, std::span<Vec3> ti, std::span<Vec3> tj);

}  // namespace densus
