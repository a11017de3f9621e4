// The two plates and the particles' contact state against them.
#pragma once
#include <cstddef>
#include <vector>

#include "ecs/components/vec3.hpp"

namespace densus {

// Per-particle contact state against the two plate planes (index 0 bottom, 1 top).
struct WallContacts {
  std::vector<Vec3> spring[2];
  std::vector<Vec3> force[2];   // force on the particle from plate w
  std::vector<Vec3> torque[2];  // its torque on the particle
  std::vector<double> gap[2];
  std::vector<double> slip[2];  // Coulomb slip dissipation of this step (kernels/contact.hpp), 0 out of contact
  void resize(std::size_t n);
};

// A plate: a plane at height y with its glued first layer moving rigidly with it.
struct Plate {
  double y = 0;
  Vec3 vel;         // plate velocity (x prescribed, y from the servo for the top plate)
  double mass = 0;  // plate plus glued particles (servo inertia)
  Vec3 force;       // force on the plate body from the free particles (last step)
};

}  // namespace densus
