// A fingerprint of each component of a World, by the names the systems declare ("particles.pos",
// "pairs.f_contact", "fluid.pressure", ...): a hash of its bytes. Comparing the fingerprints before and after a
// system runs shows what it wrote, which Schedule::check_writes holds against its declared writes.
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "ecs/world.hpp"

namespace densus {

std::map<std::string, uint64_t> component_fingerprints(const World& w);

}  // namespace densus
