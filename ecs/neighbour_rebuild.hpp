// The rebuild policy of the pair list (and of the kept triangulation: lubrication edges, pore network).
#pragma once
#include "ecs/access.hpp"
#include "ecs/run_record.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Pairs are listed while |l| < (a_i + a_j) * range + skin.
double pair_range(const Settings& set);

// What the Verlet test reads: the positions against the build's reference, the cell and the plates.
using RebuildDueView = View<Reads<key::particles::pos, key::particles::radius, key::particles::body, key::box,
                                  key::plates, key::clock, key::neighbour_reference>,
                            Writes<>>;
// Whether the list may have gone stale (Verlet skin test, affine part removed under shear). A network the
// pore_network system built, started or adopted this step also rebuilds it (ecs/systems/neighbours.cpp);
// the pore network's own rebuild policy (the pore_network system, which acts first): ecs/pore_flow_build.hpp.
bool rebuild_due(const Settings& set, RebuildDueView v);

inline bool reordered(const Settings& s) { return s.reorder; }
inline bool reordered_coupled(const Settings& s) { return s.reorder && s.fluid_coupling; }
// A rebuild writes the list and every pair field on it (rebuild_pairs carries the kept ones over), the index,
// the reference, the triangulation of an uncoupled lubricated run; with the Morton reorder (neighbours.reorder)
// every per-particle array as well: the particle table's fields, the plate contacts, the viscous rates, the
// fluid forces and the network's particle indices.
using NeighbourView =
    View<Reads<key::particles::pos, key::particles::radius, key::particles::body, key::box, key::plates, key::clock,
               key::neighbour_reference, If<coupled, key::fluid::mesh_action>, If<coupled, key::fluid::network>>,
         Writes<key::pair_table, key::pairs::index, key::neighbour_reference, key::mesh,
                If<reordered, key::particle_table>, If<reordered, key::wall_table>,
                If<reordered, key::particles::lub_rate>, If<reordered, key::particles::f_fluid>,
                If<coupled, key::fluid::network>, If<reordered_coupled, key::fluid::next_network>>>;
// New pair list (cell list, plus the triangulation edges under shear when lubrication uses them),
// carrying the persisting pair state; rebuilds the CSR index and the reference positions.
void rebuild_neighbours(const Settings& set, NeighbourView v, RunRecord& rec);  // rec: builds and their clock

}  // namespace densus
