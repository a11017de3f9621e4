// The rebuild policy of the pair list (and of the kept triangulation: lubrication edges, pore network).
#pragma once
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Pairs are listed while |l| < (a_i + a_j) * range + skin.
double pair_range(const Settings& set);
// New pair list (cell list, plus the triangulation edges under shear when lubrication uses them),
// carrying the persisting pair state; rebuilds the CSR index and the reference positions.
void rebuild_neighbours(const Settings& set, World& w);
// The DEM-PFV pore network (fluid.coupling) from the current positions and plates, or from given build
// inputs (a restart rebuilds the network it saved); accumulates the build timings in w.fluid.
void rebuild_pore_flow(const Settings& set, World& w, const std::vector<Vec3>* build_pos = nullptr,
                       const double* build_y = nullptr);
// A restart keeps the network's build inputs, not the network: rebuild it from them (same mesh, same
// factor) if it is missing in the shear phase of a coupled run. Called before the rebuild test.
void restore_pore_flow(const Settings& set, World& w);
// Whether the list may have gone stale (Verlet skin test, affine part removed under shear).
bool rebuild_due(const Settings& set, const World& w);

}  // namespace densus
