// The implicit lubrication solve's scratch and statistics (kernels/lubrication_implicit.hpp), in a
// header of its own so that the World can hold it without including the kernels.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ecs/components/vec3.hpp"

namespace densus {

// Scratch of the solve (sized on first use) and its statistics.
struct LubSolverWork {
  std::vector<Vec3> x_v, x_w, r_v, r_w, z_v, z_w, p_v, p_w, q_v, q_w, b_v, b_w;
  std::vector<double> block_inv;  // 12 per sphere: inverse translation and rotation blocks (upper)
  std::vector<Vec3> pair_n;       // per pair: n of this step
  std::vector<double> pair_l;     // per pair: levers a_i + h/2, a_j + h/2
  // The viscous pairs of this step packed once per step, in pair order, 16 per block in structure-of-arrays
  // lanes (kernels/lubrication_product.hpp): what every product reads, what it wrote, and the applied forces
  // summed over the solve.
  struct alignas(64) Lanes {
    static constexpr int n = 16;
    double nx[n], ny[n], nz[n], li[n], lj[n];
    double cn[n], cs[n], cr[n], ct[n];  // nu_n (0 when the Maxwell element carries the normal film), nu_s, nu_r, nu_t
    double out[9][n];                   // the last product: force on i, torque on i, torque on j (x, y, z each)
    double applied[9][n];               // the applied forces: f(u- + theta x0) + theta sum alpha_k f(p_k)
    double diag[18][n];  // the pair's terms of the diagonal blocks of A: translation, rotation of i, of j (Sym3 order)
    uint32_t q[n], a[n], b[n];
  };
  std::vector<Lanes> lanes;
  std::size_t active = 0;      // viscous pairs packed (the last block's lanes past it are inert copies)
  std::vector<uint32_t> slot;  // per pair: its lane (block 16 + lane), or none: not viscous
  // Per sphere, its viscous pairs in the CSR order (PairIndex), each as 2 slot + (0: the sphere is i, 1: j), at
  // the CSR's own offsets: sphere k's are vis_entries[offsets[k], offsets[k] + vis_count[k]).
  std::vector<uint32_t> vis_count, vis_entries;
  std::vector<double> partial;  // per-block partial sums of a dot product
  int last_iterations = 0;
  double last_residual = 0;  // relative: |M^-1 r| / |x| in the kinetic-energy norm
  int64_t solves = 0, iterations = 0;
  int64_t seen_solves = 0, seen_iterations = 0;
  // Mean iterations per solve since the last call (an observable).
  double mean_iterations_since_last() {
    const double m = solves > seen_solves ? double(iterations - seen_iterations) / double(solves - seen_solves) : 0;
    seen_solves = solves;
    seen_iterations = iterations;
    return m;
  }
};

}  // namespace densus
