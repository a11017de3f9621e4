// What a run counts and times: builds, factorisation fallbacks and wall-clock parts, for the log and
// summary.json. Not state: a continued run counts anew from its restart (the restart table,
// ecs/io/restart_state.hpp, lists the state). Held by the run beside the World (ecs/simulation.hpp) and handed
// to the systems in their Step (ecs/schedule.hpp).
#pragma once
#include <cstdint>

namespace densus {

struct RunRecord {
  int64_t triangulation_builds = 0;  // kept-mesh builds in the shear phase (lubrication edges, pores)
  double triangulation_seconds = 0;  // wall time in the triangulation (inside the neighbours system)
  struct Flow {
    int64_t builds = 0;             // pore network builds in the shear phase
    double builds_from_strain = 0;  // the strain `builds` started counting at (a restart counts anew)
    // Factorisations accepted only with a diagonal shift (flow/pressure_solver.hpp): how many, the largest
    // shift relative to the matrix's largest diagonal, and the shear step of the first.
    int64_t fallback_factorisations = 0;
    double worst_relative_shift = 0;
    int64_t first_fallback_step = -1;
    double seconds_triangulation = 0, seconds_network = 0, seconds_factorisation = 0, seconds_solve = 0,
           seconds_forces = 0;
    double seconds_wait = 0;  // the step waiting for a lagged build still running at its adoption step
    // The elimination order carried from the last network (flow/order_carry.hpp): builds that used it, and
    // builds whose carried order was refused for its fill (METIS ordered instead).
    int64_t orders_carried = 0, orders_refused = 0;
    // Lagged builds: how stale each network was when adopted, its edge change (PoreFlow::edge_change) from
    // the build positions to the adoption step's, in mean radii (the criterion fires at 2
    // lubrication.rebuild_displacement): the sum and the largest, over `adoptions`.
    int64_t adoptions = 0;
    double adoption_edge_change_sum = 0, adoption_edge_change_max = 0;
  } flow;
};

}  // namespace densus
