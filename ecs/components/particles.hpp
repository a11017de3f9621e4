// Particle components, one contiguous array per field.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ecs/components/vec3.hpp"

namespace densus {

enum class Body : uint8_t { free = 0, bottom = 1, top = 2 };

struct Particles {
  std::vector<Vec3> pos, vel, omega, force, torque;
  std::vector<double> radius, mass, inertia;
  std::vector<int64_t> id;
  std::vector<uint8_t> body;  // Body: free or glued to a plate
  std::size_t size() const { return pos.size(); }
  void resize(std::size_t n);
  void add(const Vec3& p, double r, double density, int64_t ident);
};

}  // namespace densus
