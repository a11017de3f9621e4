// Gather of pair forces per particle (fixed order, no atomics) and the leapfrog integrator.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/components/box.hpp"
#include "ecs/components/pairs.hpp"
#include "ecs/components/plates.hpp"

namespace densus {

// One enabled pair term: force on i, torques on i and j (per pair; empty spans: no torque).
struct PairForceTerm {
  std::span<const Vec3> force, torque_i, torque_j;
};

// force_k = sum of the terms over k's pairs (in the CSR order) plus the plate contacts.
void gather_forces(std::span<const uint32_t> pair_i, const PairIndex& index, std::span<const PairForceTerm> terms,
                   const WallContacts& walls, std::span<Vec3> force, std::span<Vec3> torque);

struct IntegrateParams {
  double dt = 1e-4;
  double damping = 0;  // Cundall local damping (YADE's NewtonIntegrator), 0 = off
  Vec3 plate_vel[2];
};

// Leapfrog (second order): v(t+dt/2) = v(t-dt/2) + F(t)/m dt, x(t+dt) = x(t) + v(t+dt/2) dt, and the
// same for the spin (spheres need no orientation). Glued spheres move with their plate.
// Returns the index of the first particle whose state is no longer finite, or -1.
long integrate(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
               std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
               std::span<const double> mass, std::span<const double> inertia, std::span<const uint8_t> body);

// The same with stored inverses (1/m, 1/I per particle, computed once when masses change): a product
// instead of two divisions per particle. Rounds dt/m as dt * (1/m), so its bits differ from
// integrate's at round-off level (the same on any thread count).
long integrate_inverse(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
                       std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
                       std::span<const double> inv_mass, std::span<const double> inv_inertia,
                       std::span<const uint8_t> body);

}  // namespace densus
