// Typed settings derived from a scene: what `densus check` prints and every system reads.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "flow/flow_params.hpp"
#include "kernels/contact_params.hpp"
#include "kernels/lubrication_params.hpp"

namespace densus {

struct Scene;  // ecs/io/scene.hpp

// Typed settings derived from a scene (what `densus check` prints). A scene key either fills one member, named
// by its schema entry (ecs/io/scene_schema.cpp, KeySpec::fill), or is derived by hand in derive_settings or
// derive_from_particles (the schema entry says `derived`).
struct Settings {
  std::string scene_name;
  std::size_t particles = 0;
  bool generated = true;
  double density = 0, radius_mean = 0, radius_max = 0;  // the mean and largest radius of the particles
  // A generated packing (ecs/setup.cpp): the seed, the uniform range of the radii drawn (particles.radius_min,
  // radius_max), the loose packing's solid fraction, and the box (a size 0 is derived from the solid volume,
  // box.solid_fraction and box.aspect).
  int64_t seed = 0;
  double draw_radius_min = 0, draw_radius_max = 0, initial_solid_fraction = 0;
  double box_length_x = 0, box_length_z = 0, box_height = 0, box_solid_fraction = 0, box_aspect = 0;
  double step_factor = 0;  // time.step_factor: dt = factor * the contact limit (unless time.dt is given)
  ContactParams contact;
  double contact_damping = 0;  // Cundall local damping in the shear phase
  double prepare_damping = 0, prepare_tan_phi = 0, prepare_plate_speed = 0, prepare_stress_tolerance = 0;
  double prepare_unbalanced = 0;
  int64_t prepare_max_steps = 0;
  bool prepare = true;
  double skin = 0;
  bool reorder = true;  // particles in Morton order at neighbour rebuilds (neighbours.reorder)
  double dt = 0, dt_crit = 0, dt_prepare = 0;
  std::string dt_limit;  // what limits dt
  double normal_stress = 0, shear_rate = 0, inertial_number = 0, Iv = 0, viscosity = 0;
  bool servo = true, initial_profile = true;
  // shear.rate_control = "rate": the plates' relative speed is reset every step to V = gammadot H, H the gap
  // between the plate planes at the end of the step (kernels/plates.hpp hold_shear_rate), so the rate run is
  // the nominal one; false ("velocity", the paper's protocol): V = gammadot H_0 fixed at the start of the shear.
  bool hold_rate = false;
  // shear.boundary = "lees_edwards": no plates, periodic in y with sheared images (ecs/components/box.hpp), L_y
  // servoed on sigma_yy (ecs/systems/lees_edwards.cpp) at the rate le_servo_rate * gammadot per unit error.
  bool lees_edwards = false;
  double le_servo_rate = 1;
  double plate_mass = 0, glue_gap = 0;
  double strain = 0;   // target strain (when steps < 0)
  int64_t steps = -1;  // fixed shear steps, or -1
  double average_from_strain = 0;
  int64_t blocks = 10, observe_interval = 200, snapshot_interval = 20000, threads = 0, pairs_interval = 0;
  bool progress = true;
  bool energy_budget = false;  // output.energy_budget: the shear's energy books (ecs/systems/energy.cpp)
  // lubrication
  bool lubrication = false;
  LubricationParams lub;
  bool triangulation = false;  // pairs from the regular triangulation (else the cut-off)
  double tri_rebuild_displacement = 0;
  int64_t tri_rebuild_interval = 0;
  double lub_step_factor = 0.2, dt_lub = 0;
  // DEM-PFV coupling (fluid.coupling with a viscosity): the pore network on the kept triangulation
  bool fluid_coupling = false;
  // fluid.rebuild = "edges": the kept network is rebuilt when a pore edge stretched (neighbour_rebuild.cpp),
  // the pair list alone on its skin; "displacement": both together on the Verlet bound.
  bool flow_rebuild_edges = false;
  // fluid.rebuild_lag: a due network is built at once and adopted this many steps later (0: at once); the build
  // runs on its own thread meanwhile when the run has more than one.
  int64_t flow_rebuild_lag = 0;
  // fluid.rebuild_predict: a lagged build is made from the positions extrapolated to its adoption step.
  bool flow_rebuild_predict = true;
  FlowParams flow;  // its viscosity is Settings::viscosity, known once the shear rate is (taken at each build)
  double target_mu_err = 0;        // run.target_mu_err: stop once the steady mu has this standard error (0: off)
  double target_mu_rel_err = 0;    // run.target_mu_rel_err: the same as a fraction of mu (0: off)
  bool fluid_viscous_stress = false;  // fluid.viscous_stress: the suspending fluid's eta gammadot in sigma_xy and T_x
  double guard_overlap = 0.25;  // largest delta/a before the overlap guard stops the run (run.guard_overlap)
  double warn_overlap = 0.25;   // delta/a above which the run warns once and goes on (run.warn_overlap)
  std::vector<std::string> warnings;
  // Member by member (the scene-key tests compare the settings two scenes give).
  bool operator==(const Settings&) const = default;
};

// The scene-only part (no particles needed): the keys bound in the schema, then the derived ones;
// derive_from_particles (ecs/time_step.hpp) completes it.
Settings derive_settings(const Scene& scene);
std::string describe(const Settings& s);  // `densus check` text
// A strain cap (run.strain) at or before the start of the averaging window (run.average_from_strain) leaves no
// sample to average: SceneError naming both keys (the Simulation checks it, so `densus check` does too).
void check_averaging_window(const Scene& scene, const Settings& settings);

// Predicates for the schedule (System::enabled, Access::when).
inline bool always(const Settings&) { return true; }
inline bool lubricated(const Settings& s) { return s.lubrication; }
inline bool coupled(const Settings& s) { return s.fluid_coupling; }
// A triangulation is kept in the shear phase: for the lubrication edges or the pore network.
inline bool stopping_rule(const Settings& s) { return s.target_mu_err > 0 || s.target_mu_rel_err > 0; }
inline bool meshed(const Settings& s) { return s.triangulation || s.fluid_coupling; }

}  // namespace densus
