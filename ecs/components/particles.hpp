// Particle components, one contiguous array per field of ecs/components/particle_fields.hpp.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ecs/components/particle_fields.hpp"
#include "ecs/components/vec3.hpp"

namespace densus {

enum class Body : uint8_t { free = 0, bottom = 1, top = 2 };

struct ParticleFieldInfo {
  const char* name;
  const char* public_name;
  const char* doc;
};

struct Particles {
#define DENSUS_X(name, T, public_name, doc) std::vector<T> name;
  DENSUS_PARTICLE_FIELDS(DENSUS_X)
#undef DENSUS_X
  std::size_t size() const { return pos.size(); }
  void resize(std::size_t n);
  void add(const Vec3& p, double r, double density, int64_t ident);
  // f(info, vector) for every field of the table, in its order.
  template <class F>
  void for_each_field(F&& f) {
#define DENSUS_X(name, T, public_name, doc) f(ParticleFieldInfo{#name, public_name, doc}, name);
    DENSUS_PARTICLE_FIELDS(DENSUS_X)
#undef DENSUS_X
  }
  template <class F>
  void for_each_field(F&& f) const {
    const_cast<Particles*>(this)->for_each_field([&](const ParticleFieldInfo& info, const auto& v) { f(info, v); });
  }
};

// The table as data (names and docs), for the restart table and `densus check`.
const std::vector<ParticleFieldInfo>& particle_fields();

}  // namespace densus
