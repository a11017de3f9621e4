// Writes the /pairs frame the pair_rows system took at the force instant of this step, once the step
// is over (frame attributes step, time, strain and box_edges are those of the end of the step, the
// same as the observables of that step), every output.pairs_interval shear steps.
#include "ecs/io/snapshot.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {
namespace {
// the rows, written out, are cleared
using PairExportView =
    View<Reads<key::pair_table, key::box, key::plates, key::clock>, Writes<key::pairs::rows, key::run_pairs>>;

void run(PairExportView v, Step& c) {
  PairRows& rows = v.get<key::pairs::rows>();
  if (!rows.ready) return;  // rows taken at this step's force instant (pair_rows)
  c.out->pairs_frame(v);
  rows.ready = false;
  c.out->flush();
}
}  // namespace

extern const System pair_export = make_system<PairExportView>(
    "pair_export", [](const Settings& s) { return s.pairs_interval > 0; }, run, {in_shear, {&pairs_steps}, true});

}  // namespace densus::systems
