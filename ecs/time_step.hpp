// Time-step analysis and the particle-dependent settings: the shear rate from I (d = 2 mean radius), the
// viscosity from Iv, the contact limit sqrt(m / k_n) of the stiffest sphere on a plate (docs/model.md section 4) and,
// with lubrication, the viscous rate of the stiffest pair at h = eps (kernels/lubrication.hpp).
#pragma once
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Completes `set` (particles, radii, shear rate, viscosity, Iv, dt, dt_prepare, dt_limit) from the particles.
void derive_from_particles(const Scene& scene, const Particles& p, Settings& set);

}  // namespace densus
