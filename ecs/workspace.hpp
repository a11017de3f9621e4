// Scratch of the systems: buffers a step fills and reads again within the same step (or keeps only to avoid
// allocating), never state. Held by the run beside the World (ecs/simulation.hpp) and handed to the systems
// in their Step (ecs/schedule.hpp); a restart neither saves nor needs it (ecs/io/restart_state.hpp lists the state).
#pragma once
#include <vector>

#include "kernels/lubrication_work.hpp"

namespace densus {

struct Workspace {
  // Implicit lubrication: the conjugate-gradient vectors, the packed viscous pairs and the iteration counts
  // (kernels/lubrication_work.hpp). Its z_v, z_w are the step's midpoint velocities, which the film power
  // (lubrication, energy) and the /pairs rows (pair_rows) read after the solve of the same step.
  LubSolverWork lub;
  std::vector<double> pair_power;  // per pair: film power, summed in pair order by the energy system
};

}  // namespace densus
