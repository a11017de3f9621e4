// Test-only fault injection for the run-time guards (ecs/systems/guards.cpp). When set, it is called on every
// guard step just before the checks, with the world the checks then read: a test corrupts one value the way a
// sign or lever error in a kernel would (e.g. a film's power made positive) and asserts that the production
// guard code stops the run. Empty in every run of the densus binary (nothing outside tests sets it).
#pragma once
#include <functional>

namespace densus {
struct World;
extern std::function<void(World&)> guard_fault_hook;
}  // namespace densus
