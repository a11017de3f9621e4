#include "ecs/time_step.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ecs/particle_order.hpp"
#include "ecs/io/scene.hpp"
#include "kernels/guards.hpp"
#include "kernels/lubrication_implicit.hpp"

namespace densus {

namespace {

void warn_once(Settings& set, const std::string& m) {
  if (std::find(set.warnings.begin(), set.warnings.end(), m) == set.warnings.end()) set.warnings.push_back(m);
}

// The stress scale of the lubrication films at the imposed rate (kernels/guards.hpp guard_film_compression):
// a warning above kFilmWarn = 0.15; refused where the films would push spheres a whole radius into each other
// (delta/a >= 1, four times the default guard: the soft-contact model then means nothing, and the overlap
// guard would stop the run once the preparation was paid).
void check_film_compression(const Scene& s, Settings& set) {
  if (!set.lubrication || !(set.shear_rate > 0) || !(set.viscosity > 0)) return;
  const GuardReport r =
      guard_film_compression(set.viscosity * set.shear_rate, set.contact.kn_over_r, kFilmWarn);
  if (!r.tripped()) return;
  if (r.value.x >= 1)
    throw SceneError(s.at(s.has("fluid.viscous_number") ? "fluid.viscous_number" : "fluid.viscosity") +
                     "refused: " + r.message());
  warn_once(set, r.message());
}

}  // namespace

void derive_from_particles(const Scene& s, const Particles& p, Settings& set) {
  const double rho = set.density;
  set.particles = p.size();
  {
    // Summed in id order: the mean (and the shear rate and viscosity derived from it) has the same bits
    // whatever order the particles are stored in (neighbours.reorder; a restart derives it again).
    double rs = 0;
    set.radius_max = 0;
    const std::vector<uint32_t> by_id = id_order(p.id);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double r = p.radius[by_id.empty() ? k : by_id[k]];
      rs += r;
      set.radius_max = std::max(set.radius_max, r);
    }
    set.radius_mean = rs / double(p.size());
  }
  // Shear rate from the scene (alternatives), with d = 2 * mean radius.
  if (s.has("shear.shear_rate")) {
    set.shear_rate = s.real("shear.shear_rate");
    set.inertial_number =
        set.normal_stress > 0 ? set.shear_rate * 2 * set.radius_mean * std::sqrt(rho / set.normal_stress) : 0;
  } else {
    set.inertial_number = s.real("shear.inertial_number");
    if (set.inertial_number > 0 && !(set.normal_stress > 0))
      throw SceneError(s.at("shear.inertial_number") + "needs shear.normal_stress > 0");
    set.shear_rate =
        set.inertial_number > 0 ? set.inertial_number / (2 * set.radius_mean * std::sqrt(rho / set.normal_stress)) : 0;
  }
  if (s.has("fluid.viscous_number")) {
    if (!(set.shear_rate > 0 && set.normal_stress > 0))
      throw SceneError(s.at("fluid.viscous_number") + "needs a shear rate and a normal stress > 0");
    set.viscosity = s.real("fluid.viscous_number") * set.normal_stress / set.shear_rate;
    set.lub.viscosity = set.viscosity;
  }
  set.Iv = set.normal_stress > 0 ? set.viscosity * set.shear_rate / set.normal_stress : 0;
  check_film_compression(s, set);
  // Time step: the stiffest element is a sphere on a plate, k = kn_over_r * 2 a_k (docs/model.md section 4).
  double dt_crit = 1e300;
  long stiff = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double d = std::sqrt(p.mass[k] / (set.contact.kn_over_r * 2 * p.radius[k]));
    if (d < dt_crit) {
      dt_crit = d;
      stiff = long(k);
    }
  }
  set.dt_crit = dt_crit;
  std::ostringstream lim;
  lim << "contact stiffness of particle " << p.id[stiff] << " on a plate (sqrt(m/k_n) = " << dt_crit << " s)";
  set.dt_limit = lim.str();
  // Lubrication (explicit scheme): the viscous rate of one pair at h = eps with the largest partner
  // bounds dt for accuracy; the implicit scheme has no viscous limit (dt_lub = 1e300).
  set.dt_lub = 1e300;
  if (set.lubrication) {
    const LubTimeStep lt =
        lubrication_time_step(set.lub, p.radius, p.mass, p.inertia, rho, set.radius_max, set.contact.roughness);
    set.dt_lub = lt.dt;
    const long which = long(lt.which);
    if (!s.has("time.dt") && set.lub_step_factor * set.dt_lub < set.step_factor * dt_crit) {
      std::ostringstream l;
      l << "lubrication of particle " << p.id[which] << " at the smallest regularised gap (1/D = " << set.dt_lub
        << " s)";
      set.dt_limit = l.str();
    }
  }
  if (s.has("time.dt")) {
    set.dt = s.real("time.dt");
    if (set.dt > dt_crit) {
      std::ostringstream e;
      e << s.at("time.dt") << "dt = " << set.dt << " s exceeds the stable limit " << dt_crit << " s set by the "
        << set.dt_limit;
      throw SceneError(e.str());
    }
    if (set.dt > 0.3 * dt_crit)
      set.warnings.push_back("time.dt is above 0.3 of the stable limit: expect poor energy conservation");
    if (set.dt > set.lub_step_factor * set.dt_lub)
      set.warnings.push_back(
          "time.dt is above lubrication.step_factor / D_lub: viscous forces are limited by the "
          "implicit factor (check max_dt_D in the summary)");
  } else {
    set.dt = std::min(set.step_factor * dt_crit, set.lub_step_factor * set.dt_lub);
  }
  set.dt_prepare = set.step_factor * dt_crit;
  if (s.has("time.dt")) set.dt_prepare = set.dt;
}

}  // namespace densus
