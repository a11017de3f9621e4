// The Lees-Edwards cell's height servo and its affine remap (shear.boundary = "lees_edwards").
// The normal load is imposed as in the plate cell, but with no plate to push: L_y follows the measured
// P_yy = -sigma_yy (contact + lubrication + kinetic virial of the whole cell) toward the target T_y with a
// first-order (Berendsen-type: Berendsen et al., J. Chem. Phys. 81 (1984) 3684, applied to one axis) law
// on the cell's strain rate,
//   dL_y/dt = L_y * rate * e,   e = clamp((P_yy - T_y) / T_y, -1, 1),
// rate = shear.le_servo_rate * gammadot in the shear phase (the cell strains in y at that fraction of the
// shear rate per unit relative stress error: a time constant 1/rate per unit error), and the preparation's
// velocity law dL_y/dt = prepare.plate_speed * e, that of the plate confinement. Closed-loop, with the
// packing's stiffness K = dP/d(strain_y) ~ k_n/a, the stress error relaxes at K rate / T_y: stable while
// dt K rate / T_y < 1 (K/T_y ~ k_n/(a T_y) = 667 for the quasi-static contact network: about 0.3 at the
// default rate = gammadot, I = 0.14, dt = 3.1e-4 s), and in strain the elastic loop answers in
// ~ T_y / (K le_servo_rate) ~ 0.002; the dilatancy of the flowing packing, which the clamp at |e| = 1 caps
// at a y strain rate of gammadot, settles in strains ~ 1 (bench/RESULTS.md, Lees-Edwards section).
// An integral law: in steady state the mean error is zero, so <P_yy> = T_y whatever the gain.
// When L_y changes every y is scaled by L_y'/L_y (affine remap, LAMMPS fix deform remap x), so no sphere
// is pushed through a face and the contacts compress uniformly.
#pragma once
#include <algorithm>
#include <span>

#include "ecs/components/vec3.hpp"

namespace densus {

// Relative stress error of the servo, clamped to [-1, 1] as the plate confinement's.
inline double le_stress_error(double P_yy, double target) { return std::clamp((P_yy - target) / target, -1.0, 1.0); }

// sigma_xy and sigma_yy parts of sum f_on_i (x) l over pairs (not divided by V): kernels/stress.hpp's
// pair_virial, two components only (the servo needs them every step).
struct VirialXyYy {
  double xy = 0, yy = 0;
};
inline VirialXyYy virial_xy_yy(std::span<const Vec3> force, std::span<const Vec3> branch) {
  VirialXyYy s;
  for (std::size_t p = 0; p < force.size(); ++p) {
    s.xy += force[p].x * branch[p].y;
    s.yy += force[p].y * branch[p].y;
  }
  return s;
}

// y -> y * s for every sphere (the cell bottom at y = 0 stays).
inline void le_remap_y(std::span<Vec3> pos, double s) {
  for (Vec3& p : pos) p.y *= s;
}

// The x offset of the image at +L_y after a step dt at image speed V, kept in [0, L_x).
inline double le_advance_offset(double offset, double V, double dt, double Lx) {
  const double o = offset + V * dt;
  return o - Lx * std::floor(o / Lx);
}

}  // namespace densus
