// The matrix-free product of the implicit lubrication solve (kernels/lubrication_implicit.hpp) over the
// viscous pairs packed in structure-of-arrays blocks of 16 lanes (LubSolverWork::Lanes): per block, the
// velocities of the two ends are gathered into lanes, the pair law (viscous_pair of kernels/lubrication.hpp,
// operation for operation) runs over all lanes in one vectorised loop (SSE2, AVX2 or AVX-512 chosen at load
// time; no fused multiply-adds: the same bits on any CPU and as the scalar law), and the per-pair results are
// written in pair order for the fixed-order CSR gather. The applied forces of the solve are summed in the
// blocks too (the drag is linear: f(u- + theta x0) + theta sum_k alpha_k f(p_k)), and written to the pairs once.
#pragma once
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

// One product over the packed pairs at (xv, xw): out = the pair law; with image_vx non-empty j's velocity is its
// Lees-Edwards image's (x are velocities). carry != 0: applied += carry out of the last product first. The
// results go to pair_f (force on i, j gets the opposite), pair_ti, pair_tj at each pair's index.
void lub_lanes_product(LubSolverWork& w, std::span<const Vec3> xv, std::span<const Vec3> xw,
                       std::span<const double> image_vx, double carry);
// applied = out (the start of the sum), or applied += carry out (carry != 0), over the packed pairs.
void lub_lanes_start_applied(LubSolverWork& w);
void lub_lanes_carry(LubSolverWork& w, double carry);
// The applied forces to the pairs' f (force on i), ti, tj.
void lub_lanes_write_applied(const LubSolverWork& w, std::span<Vec3> f, std::span<Vec3> ti, std::span<Vec3> tj);

}  // namespace densus
