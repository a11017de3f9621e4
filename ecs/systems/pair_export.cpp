// Writes the /pairs frame the pair_rows system took at the force instant of this step, once the step
// is over (frame attributes step, time, strain and box_edges are those of the end of the step, the
// same as the observables of that step), every output.pairs_interval shear steps.
#include "ecs/io/snapshot.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {

extern const System pair_export{
    "pair_export",
    {"pairs.rows", "box", "plates", "clock"},
    {"run.h5:/pairs", "pairs.rows"},  // the rows, written out, are cleared
    [](const Settings& s) { return s.pairs_interval > 0; },
    [](Context& c) {
      World& w = c.world;
      if (!w.pair_rows.ready) return;  // rows taken at this step's force instant (pair_rows)
      c.out->pairs_frame(w);
      w.pair_rows.ready = false;
      c.out->flush();
    },
    {in_shear, {&pairs_steps}, true},
};

}  // namespace densus::systems
