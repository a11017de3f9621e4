// The one list of scene keys: the Settings member each fills, type, default, range, unit and meaning. The loader,
// `--set`, derive_settings, `densus check` and scenes/README.md all come from this table.
#include <limits>
#include <string>
#include <type_traits>

#include "ecs/io/scene.hpp"
#include "ecs/settings.hpp"

namespace densus {
namespace {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double big = 9.0e18;
using K = KeyType;

// A key's value into the member of its type: bool, an integer type (from int64), double or string.
template <class T>
void assign(T& member, const Value& v) {
  if constexpr (std::is_same_v<T, bool>)
    member = std::get<bool>(v);
  else if constexpr (std::is_integral_v<T>)
    member = T(std::get<int64_t>(v));
  else if constexpr (std::is_floating_point_v<T>)
    member = std::get<double>(v);
  else
    member = std::get<std::string>(v);
}
}  // namespace

// The Settings member a key fills: TO(contact.kn_over_r) sets Settings::contact.kn_over_r to the key's value.
#define TO(member) [](Settings& t, const Value& v) { assign(t.member, v); }

const std::vector<KeySpec>& scene_schema() {
  static const std::vector<KeySpec> schema = {
      {"scene.name", derived, K::string, "", 0, 0, "", "name used in summary.json (default: the file name)"},
      {"particles.count", derived, K::integer, "1000", 1, 1e8, "", "number of generated spheres"},
      {"particles.seed", TO(seed), K::integer, "1", 0, big, "", "seed of the packing generator (reproducible)"},
      {"particles.radius_min", TO(draw_radius_min), K::real, "0.015", 1e-9, inf, "m",
       "smallest radius (uniform distribution)"},
      {"particles.radius_max", TO(draw_radius_max), K::real, "0.035", 1e-9, inf, "m", "largest radius"},
      {"particles.density", TO(density), K::real, "2500", 1e-9, inf, "kg/m^3", "solid density"},
      {"particles.initial_solid_fraction", TO(initial_solid_fraction), K::real, "0.3", 0.01, 0.45, "",
       "solid fraction of the random loose packing before confinement"},
      {"particles.file", derived, K::string, "", 0, 0, "",
       "explicit particles: CSV rows x,y,z,r[,vx,vy,vz[,wx,wy,wz]] (SI; needs box.length_x, box.height), or an "
       "H5MD .h5 file such as a run.h5 (its last frame; the box from its edges unless given)"},
      {"particles.inline", derived, K::rows, "", 0, 0, "",
       "explicit particles as an array of rows [x,y,z,r(,vx,vy,vz(,wx,wy,wz))]; needs box sizes"},
      {"box.length_x", TO(box_length_x), K::real, "0", 0, inf, "m",
       "periodic length in x (0: derived from N and box.solid_fraction)"},
      {"box.length_z", TO(box_length_z), K::real, "0", 0, inf, "m", "periodic length in z (0: equal to length_x)"},
      {"box.height", TO(box_height), K::real, "0", 0, inf, "m",
       "initial distance between the plates (0: derived from particles.initial_solid_fraction)"},
      {"box.solid_fraction", TO(box_solid_fraction), K::real, "0.58", 0.05, 0.74, "",
       "solid fraction used to derive the box size from N"},
      {"box.aspect", TO(box_aspect), K::real, "1.5", 0.1, 100, "", "H/L of the derived box (paper: 18a/12a)"},
      {"contact.stiffness_over_radius", TO(contact.kn_over_r), K::real, "5e5", 1e-9, inf, "Pa",
       "k_n/a; per pair k_n = value * 2 a_k a_k'/(a_k + a_k'); sphere-plate k_n = value * 2 a_k"},
      {"contact.stiffness_ratio", TO(contact.ks_ratio), K::real, "0.5", 0, 10, "", "k_s/k_n"},
      {"contact.friction_deg", derived, K::real, "30", 0, 89.9, "deg", "contact friction angle phi (Coulomb tan phi)"},
      {"contact.roughness", TO(contact.roughness), K::real, "0.035", 0, 0.5, "",
       "eps/a: asperity height over mean pair radius; a contact exists while h < eps"},
      {"contact.damping", TO(contact_damping), K::real, "0", 0, 0.99, "",
       "Cundall local numerical damping in the shear phase (0 = off, the reference model)"},
      {"time.step_factor", TO(step_factor), K::real, "0.2", 1e-6, 1, "", "dt = factor * min_k sqrt(m_k / k_n,k)"},
      {"time.dt", derived, K::real, "", 1e-15, inf, "s", "explicit time step (must not exceed the stable limit)"},
      {"neighbours.skin", TO(skin), K::real, "0.3", 1e-3, 5, "", "Verlet skin in units of the mean radius"},
      {"neighbours.reorder", TO(reorder), K::boolean, "true", 0, 0, "",
       "store the particles along a Morton curve, re-sorted at each neighbour rebuild (cache locality at large N; "
       "/particles frames stay in id order)"},
      {"prepare.enabled", TO(prepare), K::boolean, "true", 0, 0, "",
       "confine the packing under shear.normal_stress before shearing"},
      {"prepare.damping", TO(prepare_damping), K::real, "0.4", 0, 0.99, "", "local damping during confinement only"},
      {"prepare.friction_deg", derived, K::real, "", 0, 89.9, "deg",
       "friction angle during confinement (default: contact.friction_deg)"},
      {"prepare.plate_speed", TO(prepare_plate_speed), K::real, "0.1", 1e-9, inf, "m/s",
       "top plate speed cap while confining (lees_edwards: of the cell height)"},
      {"prepare.stress_tolerance", TO(prepare_stress_tolerance), K::real, "0.01", 1e-6, 1, "",
       "|T_y - target|/target to call it at rest"},
      {"prepare.unbalanced", TO(prepare_unbalanced), K::real, "0.01", 1e-9, 10, "",
       "mean net force over mean contact force to call it at rest"},
      {"prepare.max_steps", TO(prepare_max_steps), K::integer, "400000", 1, big, "",
       "give up confining after this many steps (error)"},
      {"shear.normal_stress", TO(normal_stress), K::real, "750", 0, inf, "Pa", "T_y held by the top plate servo"},
      {"shear.shear_rate", derived, K::real, "", 0, inf, "1/s", "gammadot = V/H at the start of shear",
       "shear.inertial_number"},
      {"shear.inertial_number", derived, K::real, "0.005", 0, inf, "",
       "I = gammadot d sqrt(rho/T_y), d = 2 mean radius; sets the shear rate", "shear.shear_rate"},
      {"shear.servo", TO(servo), K::boolean, "true", 0, 0, "",
       "top plate moves in y to hold T_y (false: fixed plates)"},
      {"shear.plate_mass", TO(plate_mass), K::real, "0", 0, inf, "kg",
       "plate mass added to its glued layer's mass (servo inertia)"},
      {"shear.glue_gap", TO(glue_gap), K::real, "0.015", -1, 10, "",
       "spheres with gap to a plate below (contact.roughness + glue_gap) * radius at shear start are glued (<0: none)"},
      {"shear.boundary", derived, K::string, "\"plates\"", 0, 0, "",
       "\"plates\" (the paper's cell: glued layers, top plate servo) or \"lees_edwards\" (no walls: periodic in y "
       "with sheared images, the cell height L_y servoed on sigma_yy; box.height is the initial L_y; no fluid "
       "coupling)"},
      {"shear.le_servo_rate", TO(le_servo_rate), K::real, "1", 1e-6, 100, "",
       "lees_edwards: the cell's y strain rate per unit relative error of sigma_yy, in units of the shear rate "
       "(time constant 1/(value gammadot))"},
      {"shear.rate_control", derived, K::string, "\"velocity\"", 0, 0, "",
       "what the plates hold: \"velocity\" (the paper's protocol: V = gammadot H at the start of the shear, kept; "
       "a dilating packing is sheared slower, see shear_rate_run) or \"rate\" (V = gammadot H(t) at every step, H "
       "the plate distance, so that I and Iv are the scene's; lees_edwards: the image speed gammadot L_y(t))"},
      {"shear.initial_profile", TO(initial_profile), K::boolean, "true", 0, 0, "",
       "start the shear from the affine velocity profile"},
      {"run.strain", derived, K::real, "5", 0, inf, "", "strain to shear after preparation", "run.steps"},
      {"run.steps", derived, K::integer, "", 0, big, "", "a fixed number of shear steps instead of a strain",
       "run.strain"},
      {"run.average_from_strain", TO(average_from_strain), K::real, "2", 0, inf, "",
       "start of the steady-state averaging window (run.strain must pass it; a restart that changes the physics starts "
       "it after the restart strain at the earliest)"},
      {"run.blocks", TO(blocks), K::integer, "10", 2, 10000, "", "blocks for block-averaged error bars"},
      {"run.target_mu_err", TO(target_mu_err), K::real, "0", 0, inf, "",
       "stop once mu, block-averaged after its transient (detected by MSER-5), has this standard error; run.strain "
       "stays the cap (0: off, run to run.strain; the window then starts at run.average_from_strain)"},
      {"run.target_mu_rel_err", TO(target_mu_rel_err), K::real, "0", 0, 1, "",
       "the same stopping rule with the target as a fraction of the window's mean mu (0: off; with both, the "
       "larger target stops the run)"},
      {"run.observe_interval", TO(observe_interval), K::integer, "200", 1, big, "steps",
       "observables sampling interval"},
      {"run.snapshot_interval", TO(snapshot_interval), K::integer, "20000", 1, big, "steps",
       "particle snapshots and restart state"},
      {"run.guard_overlap", TO(guard_overlap), K::real, "0.25", 0, inf, "",
       "largest contact compression (eps - h)/a before the run stops (overlap guard)"},
      {"run.warn_overlap", TO(warn_overlap), K::real, "0.25", 0, inf, "",
       "contact compression (eps - h)/a above which the run warns once (log and summary.json run_warnings) and "
       "goes on: matters where run.guard_overlap is raised above it (summary.json overlap_max has the peak)"},
      {"run.threads", TO(threads), K::integer, "0", 0, 4096, "",
       "worker threads (0: the fastest of 1, 2, 4, ... up to all cores, measured over the first shear steps; the "
       "bits do not depend on it); --threads overrides"},
      {"fluid.viscosity", derived, K::real, "0", 0, inf, "Pa s", "eta; 0 is dry (no lubrication kernel runs)",
       "fluid.viscous_number"},
      {"fluid.viscous_number", derived, K::real, "", 0, inf, "",
       "Iv = eta gammadot / T_y: sets eta from the shear rate and normal stress", "fluid.viscosity"},
      {"fluid.coupling", derived, K::boolean, "false", 0, 0, "",
       "DEM-PFV pore pressure coupling in the shear phase (needs a viscosity > 0; the confinement stays dry)"},
      {"fluid.viscous_stress", derived, K::boolean, "true", 0, 0, "",
       "add the suspending fluid's own shear stress eta gammadot (gammadot = plate velocity difference / H) to "
       "sigma_xy, T_x and mu as the part sigma_xy_fluid_viscous (the Iv term of Boyer et al. 2011; no dynamics "
       "change; false: the paper's eq. 17 stress, pairs only)"},
      {"fluid.alpha", TO(flow.alpha), K::real, "100", 1e-9, inf, "",
       "conductance calibration factor alpha of K = alpha S_f R_h^2 / (2 eta l) (eq. 3; paper: 100, glass beads: 1)"},
      {"fluid.bottom", derived, K::string, "\"no_flux\"", 0, 0, "",
       "fluid boundary at the bottom plate: \"no_flux\" or \"pressure\" (imposed fluid.bottom_pressure)"},
      {"fluid.bottom_pressure", TO(flow.bc[0].value), K::real, "0", -inf, inf, "Pa",
       "pressure imposed at the bottom plate"},
      {"fluid.top", derived, K::string, "\"pressure\"", 0, 0, "",
       "fluid boundary at the top plate: \"pressure\" (imposed fluid.top_pressure) or \"no_flux\""},
      {"fluid.top_pressure", TO(flow.bc[1].value), K::real, "0", -inf, inf, "Pa",
       "pressure imposed at the top plate (reference: 0)"},
      {"fluid.conductance_floor", TO(flow.clamp_lo), K::real, "1e-2", 1e-12, 1, "",
       "throat conductances below this fraction of the median are raised to it (YADE: 1e-4, unstable here); nearly "
       "closed pores "
       "stiffen the explicit coupling (see max_dt_D_fluid)"},
      {"fluid.conductance_ceiling", TO(flow.clamp_hi), K::real, "1e4", 1, 1e12, "",
       "throat conductances above this multiple of the median are lowered to it: throats between pores whose "
       "power centres (nearly) coincide, as in the co-spherical cells of lattices, join those pores; at 1e4 "
       "the permeability of SC and FCC lattices matches YADE's FlowEngine to 0.2 % and moves by less than "
       "0.4 % under a 1e-4 to 1e-2 jitter (bench/results/pore_flow.md)"},
      {"fluid.rebuild", derived, K::string, "\"displacement\"", 0, 0, "",
       "when the pore network is rebuilt: \"displacement\" (with every pair-list rebuild: a sphere moved "
       "min(skin/2, lubrication.rebuild_displacement)) or \"edges\" (a pore edge changed by 2 "
       "lubrication.rebuild_displacement since the build; the pair list is rebuilt alone meanwhile)"},
      {"fluid.rebuild_lag", TO(flow_rebuild_lag), K::integer, "0", 0, 1e6, "steps",
       "with fluid.rebuild = \"edges\": a network that is due is built (from the positions predicted for its "
       "adoption, fluid.rebuild_predict) while the run goes on with the current one, and used from this many steps "
       "later (the build runs on a thread of its "
       "own when the run has more than one; the result is the same on any thread count); 0: built and used at "
       "once"},
      {"fluid.rebuild_predict", TO(flow_rebuild_predict), K::boolean, "true", 0, 0, "",
       "with fluid.rebuild_lag: a lagged network is built from the positions extrapolated to the step that adopts "
       "it (x + lag dt v, the plates likewise), so it fits the packing it serves rather than the one of the step "
       "it was started at (reference scene: more accurate, and due about half as often); false: from that step's "
       "positions (without lubrication the velocities decorrelate within the lag: no fewer builds, and at "
       "N = 1000 a run 1.08 times longer with the prediction)"},
      {"fluid.carry_order", TO(flow.carry_order), K::boolean, "true", 0, 0, "",
       "the pressure matrix's fill-reducing order carried from one network build to the next (a kept pore keeps "
       "its place, METIS orders again when the fill grows by half): a build's ordering costs half its "
       "factorisation otherwise; false: METIS at every build (the same physics, other round-off)"},
      {"fluid.gradient_x", TO(flow.gradient.x), K::real, "0", -inf, inf, "Pa/m",
       "macroscopic pressure gradient along the periodic x"},
      {"fluid.gradient_z", TO(flow.gradient.z), K::real, "0", -inf, inf, "Pa/m",
       "macroscopic pressure gradient along the periodic z"},
      {"lubrication.normal", TO(lub.normal), K::boolean, "true", 0, 0, "",
       "normal lubrication (Frankel & Acrivos, Maxwell visco-elastic)"},
      {"lubrication.shear", TO(lub.shear), K::boolean, "true", 0, 0, "", "shear lubrication (Frankel & Acrivos)"},
      {"lubrication.rolling", TO(lub.rolling), K::boolean, "true", 0, 0, "", "rolling torque (Jeffrey & Onishi)"},
      {"lubrication.twisting", TO(lub.twisting), K::boolean, "true", 0, 0, "", "twisting torque (Jeffrey & Onishi)"},
      {"lubrication.pairs", derived, K::string, "\"cutoff\"", 0, 0, "",
       "\"triangulation\" (regular triangulation edges) or \"cutoff\""},
      {"lubrication.cutoff", derived, K::real, "0.5", 0, 10, "", "with pairs = \"cutoff\": pairs with h < cutoff * a"},
      {"lubrication.rolling_prefactor", TO(lub.rolling_prefactor), K::real, "0.15", 0, 10, "",
       "c_r of nu_r: 3/20 (Jeffrey & Onishi, default) or the paper's printed 3/2"},
      {"lubrication.viscoelastic", TO(lub.viscoelastic), K::boolean, "true", 0, 0, "",
       "Maxwell element in series with the normal film"},
      {"lubrication.regularisation", derived, K::string, "\"max\"", 0, 0, "",
       "gap used in the coefficients: \"max\" = max(h, eps), \"shift\" = max(h, 0) + eps (authors' code)"},
      {"lubrication.gap_floor", TO(lub.gap_floor), K::real, "1", 1e-3, 1, "",
       "with \"max\": h_reg = max(h, gap_floor * eps); below 1 the coefficients keep growing inside the contact range"},
      {"lubrication.rebuild_displacement", TO(tri_rebuild_displacement), K::real, "0.2", 1e-3, 10, "",
       "triangulation rebuilt when a sphere moved this far (units of mean radius) since the last build"},
      {"lubrication.rebuild_interval", TO(tri_rebuild_interval), K::integer, "0", 0, big, "steps",
       "also rebuild every this many steps (0: off)"},
      {"lubrication.step_factor", TO(lub_step_factor), K::real, "0.1", 1e-6, 10, "",
       "explicit integration: dt <= factor / D_lub, D_lub the viscous rate of one pair at h = eps (accuracy; "
       "stability needs none)"},
      {"lubrication.integration", derived, K::string, "\"implicit\"", 0, 0, "",
       "instantaneous viscous terms: \"implicit\" (particle-level theta-method solve, no viscous dt limit) or "
       "\"explicit\" (limiting factor, dt <= step_factor / D_lub)"},
      {"lubrication.theta", TO(lub.theta), K::real, "0.5", 0.5, 1, "",
       "implicit: 0.5 midpoint (second order), 1 backward Euler"},
      {"lubrication.tolerance", TO(lub.tolerance), K::real, "1e-2", 1e-14, 0.1, "",
       "implicit: conjugate-gradient velocity error relative to the step's velocity change (kinetic-energy norm)"},
      {"lubrication.max_iterations", TO(lub.max_iterations), K::integer, "500", 1, 1000000, "",
       "implicit: a step whose solve needs more iterations stops the run"},
      {"output.pairs_interval", TO(pairs_interval), K::integer, "0", 0, big, "steps",
       "per-pair microstructure export (0: off)"},
      {"output.progress", TO(progress), K::boolean, "true", 0, 0, "",
       "progress lines (strain, steps/s, ETA) on stderr"},
      {"output.energy_budget", TO(energy_budget), K::boolean, "false", 0, 0, "",
       "the shear's energy books every step (work of the plates, slip and film dissipation, kinetic and elastic "
       "energy, their residual: observables energy_* and summary.json); a diagnostic that costs about 6 % of a "
       "dry step and 17 % of a lubricated one at N = 1000 (bench/results/performance.md)"},
  };
  return schema;
}

#undef TO

const KeySpec* find_key(const std::string& key) {
  for (const auto& k : scene_schema())
    if (key == k.key) return &k;
  return nullptr;
}

}  // namespace densus
