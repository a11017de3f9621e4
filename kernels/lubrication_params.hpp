// The pair lubrication's parameters (kernels/lubrication.hpp, lubrication_implicit.hpp; docs/model.md section 3):
// what the settings hold and the lubrication kernels read, without the kernels' declarations.
#pragma once

namespace densus {

struct LubricationParams {
  double viscosity = 0;
  bool normal = true, shear = true, rolling = true, twisting = true;
  bool viscoelastic = true;
  bool shift = false;        // regularisation: false "max", true "shift"
  double gap_floor = 1;      // "max": h_reg = max(h, gap_floor * eps)
  double roughness = 0.035;  // eps / a
  double rolling_prefactor = 0.15;
  double kn_over_r = 5e5;
  double cutoff = -1;  // >= 0: only pairs with h < cutoff * a (pairs = "cutoff")
  double dt = 1e-4;
  // Integration of the instantaneous viscous terms (lubrication_implicit.hpp): true, a particle-level
  // theta-method solve; false, the explicit update with the limiting factor phi above.
  bool implicit = true;
  double theta = 0.5;        // 0.5 midpoint (second order), 1 backward Euler
  double tolerance = 1e-2;   // conjugate gradient: velocity error M^-1 r relative to the step's x (kinetic-energy norm)
  int max_iterations = 500;  // beyond it the step fails with a diagnostic
  bool operator==(const LubricationParams&) const = default;
};

}  // namespace densus
