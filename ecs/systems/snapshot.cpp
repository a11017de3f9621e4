// Particle frames and the /restart state every run.snapshot_interval shear steps; flushes run.h5.
#include "ecs/io/snapshot.hpp"
#include "ecs/schedule.hpp"

namespace densus::systems {
namespace {
void run(SnapshotView v, Step& c) {
  c.out->snapshot(v);
  c.out->flush();
}
}  // namespace

extern const System snapshot = make_system<SnapshotView>("snapshot", always, run, {in_shear, {&snapshot_steps}, true});

}  // namespace densus::systems
