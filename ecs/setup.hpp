// Set-up of a run: the particles (generated loose packing or explicit ones) in their box, the
// confinement under the normal stress until at rest, and the start of the shear (glued layers, plates).
#pragma once
#include <cstdint>
#include <functional>

#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Generates or loads the particles, sizes the box and the plates, completes `set` (ecs/time_step.hpp)
// and sets the phase's time step.
void setup_particles(const Scene& scene, Settings& set, World& w);
// At rest under the target stress: |T_y - sigma| < tol sigma and mean |F| / mean contact force < unbalanced.
bool prepared(const Settings& set, const World& w);
// Why the confinement is not at rest: T_y against its target and the unbalanced force ratio, in numbers
// (the message of a preparation that hit prepare.max_steps).
std::string not_at_rest(const Settings& set, const World& w);
// Runs `step` until prepared (tested every 100 steps); a RunError past prepare.max_steps.
// Returns the steps taken. `progress` (may be empty) is called after every step.
int64_t confine(const Settings& set, World& w, const std::function<void()>& step,
                const std::function<void()>& progress = {});
// Glues the first layers to the plates, starts the plates and the initial profile, enters the shear phase.
void begin_shear(const Settings& set, World& w);

}  // namespace densus
