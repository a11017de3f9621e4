// The rebuild policy of the pair list (and of the kept triangulation: lubrication edges, pore network).
#pragma once
#include "ecs/run_record.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Pairs are listed while |l| < (a_i + a_j) * range + skin.
double pair_range(const Settings& set);
// New pair list (cell list, plus the triangulation edges under shear when lubrication uses them),
// carrying the persisting pair state; rebuilds the CSR index and the reference positions.
void rebuild_neighbours(const Settings& set, World& w, RunRecord& rec);  // rec: builds and their clock
// The pore network's own rebuild policy (the pore_network system, which acts first): ecs/pore_flow_build.hpp.
// Whether the list may have gone stale (Verlet skin test, affine part removed under shear). A network the
// pore_network system built, started or adopted this step also rebuilds it (ecs/systems/neighbours.cpp).
bool rebuild_due(const Settings& set, const World& w);

}  // namespace densus
