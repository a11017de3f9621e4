// The two plates and their glued first layers as rigid bodies, and the top-plate servo.
#pragma once
#include <cstdint>
#include <span>

#include "ecs/components/plates.hpp"

namespace densus {

// Force on each plate body from the free spheres: the net force on its glued spheres plus the
// reaction of the plane contacts. Summed in fixed pieces and a fixed tree (fixed_reduce: the same bits on any
// thread count).
void plate_forces(std::span<const Vec3> force, std::span<const uint8_t> body, const WallContacts& walls,
                  Plate plates[2]);

// Constant normal stress with plate inertia: M dv_y/dt = F_y - T_y S (the plate body is pushed down
// by the imposed stress and up by the spheres).
inline void servo_force_controlled(Plate& top, double target_force, double dt) {
  top.vel.y += (top.force.y - target_force) / top.mass * dt;
}

// Velocity servo used while confining: v_y proportional to the stress error, capped at vmax.
inline void servo_velocity_controlled(Plate& top, double target_force, double vmax) {
  double e = (target_force - top.force.y) / target_force;
  e = e > 1 ? 1 : (e < -1 ? -1 : e);
  top.vel.y = -vmax * e;
}

// shear.rate_control = "rate": the plates' x velocities -V/2 and +V/2 for the coming step, V = gammadot H',
// H' the distance between the plate planes at the end of the step (each plate moved by its y velocity of this
// step, the servo's already set: the gap the strain increment and the observables divide by), so that the rate
// V/H' of every step is gammadot to round-off. H' differs from the mid-step gap by v_y dt / 2: at most 9e-5 of H in
// the start-up of scenes/shear_lub.toml at Iv = 0.05, 5e-6 (rms) in its steady state. Returns V.
inline double hold_shear_rate(Plate plates[2], double gammadot, double dt) {
  const double H = (plates[1].y + plates[1].vel.y * dt) - (plates[0].y + plates[0].vel.y * dt);
  const double V = gammadot * H;
  plates[0].vel.x = -0.5 * V;
  plates[1].vel.x = 0.5 * V;
  return V;
}

// Glue every free sphere touching a plate, i.e. with gap h < (roughness + glue_gap) * radius (the contact
// range plus a margin); glue_gap < 0 glues none. Returns the glued masses.
void glue_layers(std::span<const Vec3> pos, std::span<const double> radius, std::span<const double> mass,
                 const Plate plates[2], double roughness, double glue_gap, std::span<uint8_t> body,
                 double glued_mass[2]);

}  // namespace densus
