// The pore flow's parameters (flow/pore_network.hpp; docs/pore_flow.md): the plates' boundary conditions and
// the conductance clamps, what the settings hold and the network build reads, without the network.
#pragma once
#include "ecs/components/vec3.hpp"

namespace densus {

struct PlateBc {
  bool pressure = false;  // imposed pressure (Dirichlet on the pores touching the plate) or no flux
  double value = 0;
  bool operator==(const PlateBc&) const = default;
};

struct FlowParams {
  double viscosity = 1e-3;                  // eta
  double alpha = 1;                         // conductance factor of eq. 3 (paper: 100 to shorten transients)
  PlateBc bc[2] = {{false, 0}, {true, 0}};  // reference scene: no flux at the bottom, p = 0 at the top
  Vec3 gradient;                            // macroscopic pressure gradient along the periodic x and z (y ignored)
  // Documented clamps: K in [clamp_lo, clamp_hi] x the median K (scene keys fluid.conductance_floor and
  // fluid.conductance_ceiling; YADE's clampKValues bounds [1e-4, 1e2] refer to a mean of its own instead),
  // and the throat length floored at min_length x the mean radius (co-spherical cells of lattices put power
  // centres together).
  double clamp_lo = 1e-4, clamp_hi = 1e4, min_length = 1e-3;
  bool viscous_drag = true;  // false: the pressure (buoyancy-like) part of the fluid force only
  bool carry_order = true;   // the pressure matrix's elimination order carried across builds (flow/order_carry.hpp)
  bool operator==(const FlowParams&) const = default;
};

}  // namespace densus
