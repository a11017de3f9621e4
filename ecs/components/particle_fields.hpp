// The per-particle fields, declared once. Everything that handles particle components follows from this
// table: the members of Particles and their resize, the permutation of the Morton reorder
// (ecs/particle_order.cpp), the /restart write and read (ecs/io/snapshot.cpp, restart.cpp, under the field's
// name) and the state components the schedule and the restart table name ("particles.<name>").
//   X(name, type, public name, doc)
// public name: the H5MD-style name users see (the Python module's `particles()` keys, docs/python.md).
// Every field here is state (saved in /restart). Per-particle buffers that are not state (the lubrication's
// largest viscous rate, the fluid force of the last solve) live with the system that writes them.
#pragma once

#define DENSUS_PARTICLE_FIELDS(X)                                                                            \
  X(pos, Vec3, "position", "position (m)")                                                                   \
  X(vel, Vec3, "velocity", "velocity of the last half step (m/s)")                                           \
  X(omega, Vec3, "angular_velocity", "angular velocity of the last half step (1/s)")                         \
  X(force, Vec3, "force", "last step's total force (the implicit lubrication's warm start) (N)")             \
  X(torque, Vec3, "torque", "last step's total torque (N m)")                                                \
  X(radius, double, "radius", "radius (m)")                                                                  \
  X(mass, double, "mass", "mass (kg)")                                                                       \
  X(inertia, double, "inertia", "moment of inertia (kg m^2)")                                                \
  X(id, int64_t, "id", "identity, kept through reorders (the order of the scene's particles)")               \
  X(body, uint8_t, "body", "Body: 0 free, 1 glued to the bottom plate, 2 to the top one")
