// When and how the DEM-PFV pore network is (re)built in a run (docs/pore_flow.md section 3.4): with the pair
// list, on its own criterion (fluid.rebuild = "edges"), or lagged (fluid.rebuild_lag: built from one step's
// positions on the run's other thread and adopted a fixed number of steps later), and what every build is
// checked for (the factorisation, the explicit drag's stiffness).
#pragma once
#include "ecs/run_record.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// What the network does at a pair-list rebuild of this step:
// - build: rebuilt now with the pair list (no network yet, fluid.rebuild = "displacement", or due without lag);
// - keep: the current network stays (not due, or a lagged build not yet at its step);
// - start: due with a lag: the next network is started from this step's positions;
// - adopt: a lagged build reached its step: it replaces the current network now.
// Outside the shear phase of a coupled run: build (nothing of the fluid is done then).
enum class NetworkAction { build, keep, start, adopt };
// fluid.rebuild = "edges" in the shear phase of a coupled run: the network has its own criterion.
bool kept_network(const Settings& set, const World& w);
NetworkAction network_action(const Settings& set, const World& w);

// The DEM-PFV pore network (fluid.coupling) from the current positions and plates, or from given build
// inputs (a restart rebuilds the network it saved); accumulates the build timings in w.fluid.
void rebuild_pore_flow(const Settings& set, World& w, RunRecord& rec, const std::vector<Vec3>* build_pos = nullptr,
                       const double* build_y = nullptr);
// A lagged build from the current positions, adopted at step + fluid.rebuild_lag.
void start_pore_flow(const Settings& set, World& w);
// The lagged build replaces the current network (waiting for it if its thread has not finished).
void adopt_pore_flow(const Settings& set, World& w, RunRecord& rec);
// A restart keeps the network's build inputs (and those of a lagged build under way), not the network:
// rebuild it from them (same mesh, same factor) if it is missing in the shear phase of a coupled run.
// Called before the rebuild test.
void restore_pore_flow(const Settings& set, World& w, RunRecord& rec);

}  // namespace densus
