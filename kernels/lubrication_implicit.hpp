// Implicit integration of the instantaneous pair drag (shear, rolling, twisting, and the normal term
// without the Maxwell element), after Ball & Melrose, Physica A 247 (1997) 444: the drag forces are
// linear in the velocities u = (v_k, w_k), f = -R u with R = sum_p B_p' nu_p B_p the sparse symmetric
// positive semi-definite pair resistance (B_p the pair's relative velocities: v_t, the tangential and
// normal relative spin, the normal speed). The leapfrog step with the drag at the theta-point,
//   M (u+ - u-) = dt (f_other - R (u- + theta (u+ - u-))),
// is solved for Delta = u+ - u- each step:
//   (M + theta dt R) Delta = dt (f_other - R u-),
// by a matrix-free conjugate gradient (R x is one pass over the pairs with viscous_pair plus a gather in
// the fixed CSR order; dot products summed over fixed particle blocks in a fixed order, so the result is
// the same bits on any thread count), preconditioned by the inverse 3x3 translation and rotation blocks
// of each sphere, warm-started from the previous step's Delta = dt M^-1 F (the stored total forces).
// f_other is this step's contact, plate and Maxwell normal forces (the Maxwell film stays integrated
// exactly per pair, eqs. 15-16, with the approach speed of the step). The per-pair forces are then
// evaluated at u- + theta Delta and stored: they are the ones the gather applies and the stress sums, so
// action-reaction, frame invariance (R annihilates rigid motions) and the stress bookkeeping are exact
// whatever the solver residual. theta = 1/2 (midpoint) is second order and its drag dissipates exactly
// (Delta' M (u- + Delta/2) = dt u_bar' (f_other - R u_bar)): stable for any viscosity and dt, with no
// accuracy limit on dt from the viscous rates; theta = 1 (backward Euler) damps the stiffest modes
// fully but is first order. Glued spheres move with their plate: their Delta is zero in the solve.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "kernels/integrate.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/lubrication_work.hpp"

namespace densus {


// What one lubrication step reads besides the pairs.
struct LubStepInput {
  std::span<const Vec3> vel, omega;
  std::span<const Vec3> force_prev, torque_prev;  // last step's totals (warm start)
  std::span<const double> radius, mass, inertia;
  std::span<const uint8_t> body;
  const PairIndex& index;
  PairForceTerm contact;  // this step's per-pair contact forces and torques
  const WallContacts& walls;
};

// One lubrication step: coefficients, the rates D (reported as dt D), the Maxwell films, and the
// instantaneous terms, implicit (par.implicit) or explicit with phi. Writes the per-pair lubrication
// forces the gather applies. Throws std::runtime_error if the implicit solve does not converge.
void lubrication_step(const LubricationParams& par, const LubStepInput& in, const LubPairSpans& p, std::span<double> D,
                      LubSolverWork& work);

// The explicit scheme's accuracy limit 1/D of the stiffest pair (a sphere with the largest partner at the
// smallest regularised gap), and the sphere it belongs to; with the implicit scheme no viscous limit
// applies and dt = 1e300 is returned.
struct LubTimeStep {
  double dt = 1e300;
  std::size_t which = 0;
};
LubTimeStep lubrication_time_step(const LubricationParams& par, std::span<const double> radius,
                                  std::span<const double> mass, std::span<const double> inertia, double density,
                                  double radius_max, double roughness);

}  // namespace densus
