#include "ecs/settings.hpp"

#include "ecs/io/scene.hpp"
#include "kernels/guards.hpp"

#include <cmath>
#include <sstream>

namespace densus {
namespace {
constexpr double deg = M_PI / 180.0;
}  // namespace

Settings derive_settings(const Scene& s) {
  Settings t;
  // The keys bound to a member (scene_schema: KeySpec::fill); the code below derives the others.
  for (const KeySpec& k : scene_schema())
    if (k.fill) k.fill(t, s.value(k.key));
  t.scene_name = s.name;
  const double rmin = t.draw_radius_min, rmax = t.draw_radius_max;
  const bool explicit_particles =
      s.has("particles.inline") || (s.has("particles.file") && !s.text("particles.file").empty());
  t.generated = !explicit_particles;
  if (t.generated && rmin > rmax)
    throw SceneError(s.at("particles.radius_min") + "radius_min " + std::to_string(rmin) + " exceeds radius_max " +
                     std::to_string(rmax));
  t.particles = t.generated ? std::size_t(s.integer("particles.count")) : 0;
  t.contact.tan_phi = std::tan(s.real("contact.friction_deg") * deg);
  t.prepare_tan_phi =
      std::tan((s.has("prepare.friction_deg") ? s.real("prepare.friction_deg") : s.real("contact.friction_deg")) * deg);
  const std::string boundary = s.text("shear.boundary");
  if (boundary != "plates" && boundary != "lees_edwards")
    throw SceneError(s.at("shear.boundary") + "expected \"plates\" or \"lees_edwards\", got \"" + boundary + "\"");
  t.lees_edwards = boundary == "lees_edwards";
  const std::string rate_control = s.text("shear.rate_control");
  if (rate_control != "velocity" && rate_control != "rate")
    throw SceneError(s.at("shear.rate_control") + "expected \"velocity\" or \"rate\", got \"" + rate_control + "\"");
  t.hold_rate = rate_control == "rate";
  // With fluid.viscous_number, eta follows from the shear rate, known once the particles are (0 until then).
  const bool wet = s.has("fluid.viscous_number") ? s.real("fluid.viscous_number") > 0 : s.real("fluid.viscosity") > 0;
  t.viscosity = s.has("fluid.viscous_number") ? 0.0 : s.real("fluid.viscosity");
  if (s.has("run.steps"))
    t.steps = s.integer("run.steps");
  else
    t.strain = s.real("run.strain");
  // Set-up guard: a soft contact under a high stress compresses by ~ 4/kappa of a radius (kernels/guards.hpp).
  if (const GuardReport g = guard_stiffness_number(t.contact.kn_over_r, t.normal_stress); g.tripped())
    t.warnings.push_back(g.message());
  if ((t.servo || t.prepare) && !(t.normal_stress > 0))
    throw SceneError(s.at("shear.normal_stress") + "must be > 0 with the servo or the confinement on");
  t.lub.viscosity = t.viscosity;
  t.lub.roughness = t.contact.roughness;
  t.lub.kn_over_r = t.contact.kn_over_r;
  const std::string reg = s.text("lubrication.regularisation");
  if (reg != "max" && reg != "shift")
    throw SceneError(s.at("lubrication.regularisation") + "expected \"max\" or \"shift\", got \"" + reg + "\"");
  t.lub.shift = reg == "shift";
  const std::string integ = s.text("lubrication.integration");
  if (integ != "implicit" && integ != "explicit")
    throw SceneError(s.at("lubrication.integration") + "expected \"implicit\" or \"explicit\", got \"" + integ + "\"");
  t.lub.implicit = integ == "implicit";
  const std::string mode = s.text("lubrication.pairs");
  if (mode != "triangulation" && mode != "cutoff")
    throw SceneError(s.at("lubrication.pairs") + "expected \"triangulation\" or \"cutoff\", got \"" + mode + "\"");
  t.lubrication = wet && (t.lub.normal || t.lub.shear || t.lub.rolling || t.lub.twisting);
  t.triangulation = t.lubrication && mode == "triangulation";
  t.lub.cutoff = t.lubrication && !t.triangulation ? s.real("lubrication.cutoff") : -1;
  t.fluid_coupling = s.flag("fluid.coupling") && wet;
  t.fluid_viscous_stress = s.flag("fluid.viscous_stress") && wet;
  if (t.fluid_coupling && t.lees_edwards)
    throw SceneError(s.at("fluid.coupling") +
                     "the DEM-PFV coupling needs the plates (its pressure boundaries): not available with "
                     "shear.boundary = \"lees_edwards\"");
  if (s.flag("fluid.coupling") && !wet)
    t.warnings.push_back("fluid.coupling is on but the fluid has no viscosity: the coupling is off");
  t.flow.viscosity = t.viscosity;
  const char* side[2] = {"fluid.bottom", "fluid.top"};
  for (int b = 0; b < 2; ++b) {
    const std::string bc = s.text(side[b]);
    if (bc != "no_flux" && bc != "pressure")
      throw SceneError(s.at(side[b]) + "expected \"no_flux\" or \"pressure\", got \"" + bc + "\"");
    t.flow.bc[b].pressure = bc == "pressure";
  }
  const std::string rebuild = s.text("fluid.rebuild");
  if (rebuild != "displacement" && rebuild != "edges")
    throw SceneError(s.at("fluid.rebuild") + "expected \"displacement\" or \"edges\", got \"" + rebuild + "\"");
  t.flow_rebuild_edges = rebuild == "edges";
  if (t.flow_rebuild_lag > 0 && !t.flow_rebuild_edges)
    throw SceneError(s.at("fluid.rebuild_lag") + "a lagged network build needs fluid.rebuild = \"edges\"");
  return t;
}

void check_averaging_window(const Scene& s, const Settings& t) {
  if (t.steps >= 0 || t.strain > t.average_from_strain) return;
  std::ostringstream e;
  e << s.at("run.strain") << "run.strain = " << t.strain
    << " does not pass run.average_from_strain = " << t.average_from_strain << " ("
    << (s.where.count("run.average_from_strain") ? s.where.at("run.average_from_strain") : std::string("its default"))
    << "): the averaging window would be empty. Raise run.strain or lower run.average_from_strain";
  throw SceneError(e.str());
}

std::string describe(const Settings& s) {
  std::ostringstream o;
  o.precision(6);
  o << "scene: " << s.scene_name << "\n"
    << "particles: " << s.particles << (s.generated ? " (generated)" : " (explicit)") << ", mean radius "
    << s.radius_mean << " m, density " << s.density << " kg/m^3\n"
    << "dt: " << s.dt << " s (stable limit " << s.dt_crit << " s, factor " << s.dt / s.dt_crit << "), limited by "
    << s.dt_limit << "\n"
    << "normal stress: " << s.normal_stress << " Pa, shear rate: " << s.shear_rate << " 1/s, I = " << s.inertial_number
    << ", Iv = " << s.Iv << ", viscosity " << s.viscosity << " Pa s\n"
    << "rate control: "
    << (s.hold_rate ? "rate (the plates move at V = gammadot H(t) at every step: I and Iv are run as given)"
                    : "velocity (V = gammadot H at the start of the shear, kept: a dilating packing runs at a "
                      "lower I and Iv, summary.json I_run, Iv_run)")
    << "\n";
  if (s.steps >= 0)
    o << "shear: " << s.steps << " steps\n";
  else if (s.shear_rate > 0)
    o << "shear: strain " << s.strain << ", about " << std::llround(s.strain / (s.shear_rate * s.dt))
      << " steps after preparation\n";
  if (stopping_rule(s))
    o << "stopping: once the standard error of mu after the detected transient is <= " << s.target_mu_err
      << " or <= " << s.target_mu_rel_err << " mu (strain " << s.strain << " at most)\n";
  if (s.fluid_coupling)
    o << "fluid coupling: DEM-PFV, alpha " << s.flow.alpha << ", bottom "
      << (s.flow.bc[0].pressure ? "p = " + std::to_string(s.flow.bc[0].value) + " Pa" : std::string("no flux"))
      << ", top "
      << (s.flow.bc[1].pressure ? "p = " + std::to_string(s.flow.bc[1].value) + " Pa" : std::string("no flux"))
      << ", gradient (" << s.flow.gradient.x << ", " << s.flow.gradient.z << ") Pa/m, conductance floor "
      << s.flow.clamp_lo << " and ceiling " << s.flow.clamp_hi << " x median\n";
  for (const auto& w : s.warnings) o << "warning: " << w << "\n";
  return o.str();
}

}  // namespace densus
