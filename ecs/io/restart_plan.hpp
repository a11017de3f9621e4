// What a restart may change (`densus run --restart RUN --set ...`): the scene stored in RUN against the scene to
// continue with, key by key. Three kinds of keys:
//  - fixed: refused, they made the saved state or act only before it: the particle set (particles.*), the box
//    (box.*), the contact law (contact.*: the saved springs and overlaps, and dt), the time step (time.*), the
//    glued layers and plate masses (shear.boundary, shear.glue_gap, shear.plate_mass), the pair set and pore
//    network kinds (lubrication.pairs, fluid.coupling), whether there is a fluid at all (a viscosity of 0 or not);
//    past the preparation also prepare.* and shear.initial_profile (they act before the shear only);
//  - physics: accepted and announced, and the averaging window then starts at the restart strain at the earliest
//    (the window would mix two regimes otherwise): the rate and the normal stress (shear.*), the fluid
//    (fluid.viscosity, viscous_number, the pore-fluid boundaries and gradients, ...), the lubrication terms, and
//    any key not listed here;
//  - run: accepted and listed, no new window: run.*, output.*, neighbours.*, scene.name and the numerical
//    schemes (lubrication.integration, theta, tolerance, max_iterations, rebuild_*, step_factor; fluid.rebuild,
//    rebuild_lag).
// A strain (run.strain) or a step count (run.steps) the run has already passed is refused too.
#pragma once
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"

namespace densus {

enum class RestartKind { fixed, physics, run };
RestartKind restart_kind(const std::string& key, Phase phase);

struct SceneChange {
  std::string key, before, after;  // the values as short text ("(unset)" for a key one scene lacks)
  RestartKind kind;
};

struct RestartPlan {
  RestartPoint point;  // where the state stands (files, phase, step, strain)
  Scene stored;        // the scene of RUN, defaults filled in
  std::vector<SceneChange> changes;
  bool physics_changed() const;
  // "fluid.viscous_number 0.1 -> 0.2, shear.normal_stress 750 -> 1500" of the changes of one kind
  std::string list(RestartKind kind) const;
};

// Reads the restart point and the stored scene of `arg` and compares them with `scene`. Throws SceneError naming
// each key that cannot change (its stored and asked values, and why), and for a run.strain or run.steps already
// passed (with both strains or step counts); also what find_restart and read_restart_point refuse.
RestartPlan plan_restart(const std::string& arg, const Scene& scene);

}  // namespace densus
