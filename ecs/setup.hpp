// Set-up of a run: the particles (generated loose packing or explicit ones) in their box, the
// confinement under the normal stress until at rest, and the start of the shear (glued layers, plates).
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "ecs/run_record.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

// Generates or loads the particles, sizes the box and the plates, completes `set` (ecs/time_step.hpp)
// and sets the phase's time step.
// `stage` (may be empty) is told what a long set-up is doing ("placing 10000000 spheres ...").
// `poll` (may be empty) is called while a generated packing is placed (kernels/packing.hpp).
void setup_particles(const Scene& scene, Settings& set, World& w,
                     const std::function<void(const std::string&)>& stage = {},
                     const std::function<void()>& poll = {});

// The radii of a generated packing (kernels/packing.hpp random_radii: the same generator, seed, formula and
// order) reduced as they are drawn, in O(1) memory: what the box, the time step and the shear rate depend on.
struct RadiusDraws {
  std::size_t n = 0;
  double r_min = 0, r_max = 0;
  double r_sum = 0;         // summed in draw (= id) order, as derive_from_particles sums them
  double solid_volume = 0;  // summed in draw order, as kernels/stress.hpp solid_volume does
  int64_t id_min = 0, id_max = 0;  // the first sphere drawn with the smallest and with the largest radius
};
RadiusDraws draw_radii(uint64_t seed, std::size_t n, double rmin, double rmax);

// What setup_particles gives a generated scene, without placing its spheres (the packing of 10^7 spheres
// took minutes and GB): the box and the plates sized from the same draws, and `set` completed by
// derive_from_particles on a stand-in of three spheres, the draw's smallest and largest (with their ids, so
// that the time step and what limits it are the packing's) and one that gives the stand-in the draw's mean
// radius (the shear rate from I, the viscosity from Iv, to round-off). w.p is left empty; set.particles is
// the count. Only for generated scenes (set.generated); explicit ones are read by setup_particles. Returns
// the draws.
RadiusDraws setup_without_packing(const Scene& scene, Settings& set, World& w);
// At rest under the target stress: |T_y - sigma| < tol sigma and mean |F| / mean contact force < unbalanced.
bool prepared(const Settings& set, const World& w);
// Why the confinement is not at rest: T_y against its target and the unbalanced force ratio, in numbers
// (the message of a preparation that hit prepare.max_steps).
std::string not_at_rest(const Settings& set, const World& w);
// Runs `step` until prepared (tested every 100 steps); a RunError past prepare.max_steps.
// Returns the steps taken. `progress` (may be empty) is called after every step.
int64_t confine(const Settings& set, World& w, const std::function<void()>& step,
                const std::function<void()>& progress = {});
// Glues the first layers to the plates, starts the plates and the initial profile, enters the shear phase.
void begin_shear(const Settings& set, World& w, RunRecord& rec);

}  // namespace densus
