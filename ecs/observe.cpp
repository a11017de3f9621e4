#include "ecs/observe.hpp"

#include <algorithm>

#include "ecs/io/snapshot.hpp"
#include "flow/pore_flow.hpp"
#include "kernels/packing.hpp"
#include "kernels/stress.hpp"

namespace densus {
namespace {

// The particles' fields a row reads.
struct Fields {
  const std::vector<Vec3>&pos, &vel, &omega, &force;
  const std::vector<double>&radius, &mass, &inertia;
  const std::vector<uint8_t>& body;
  std::size_t size() const { return pos.size(); }
};

double kinetic_energy(const Fields& p) {
  double e = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.body[k] == uint8_t(Body::free))
      e += 0.5 * p.mass[k] * norm2(p.vel[k]) + 0.5 * p.inertia[k] * norm2(p.omega[k]);
  return e;
}

}  // namespace

void record_observables(ObserveView v, Step& c) {
  namespace P = key::particles;
  namespace Q = key::pairs;
  const Settings& set = c.settings;
  const Box& box = v.get<key::box>();
  const auto& plates = v.get<key::plates>();
  const auto clock = v.get<key::clock>();
  const Fields p{v.get<P::pos>(),    v.get<P::vel>(),  v.get<P::omega>(),   v.get<P::force>(),
                 v.get<P::radius>(), v.get<P::mass>(), v.get<P::inertia>(), v.get<P::body>()};
  const WallContacts& walls = v.get<key::wall_table>();
  const auto list = v.get<Q::list>();
  const auto& branch = v.get<Q::branch>();
  const double S = box.Lx * box.Lz;
  const double H = plates[1].y - plates[0].y;
  const double V = S * H;
  Mat3 sc =
      (pair_virial(v.get<Q::f_contact>(), branch) += plate_virial(p.pos, p.force, p.body, walls, p.radius, plates)) *
      (1 / V);
  const Mat3 si = inertial_virial(p.pos, p.vel, p.mass, p.body, plates) * (1 / V);
  Mat3 sln, sls;
  double max_dtD = 0, mean_dtD = 0;
  if (set.lubrication) {
    const auto& fn = v.get<Q::f_lub_normal>();
    const auto& fs = v.get<Q::f_lub_shear>();
    sln = pair_virial(fn, branch) * (1 / V);
    sls = pair_virial(fs, branch) * (1 / V);
    // The plates' holding of the lubrication load on the glued spheres is lubrication, not contact
    // (docs/choices.md "Stress"): moved from the holding term of sc, the total is unchanged.
    const Mat3 gn = glued_virial(p.pos, glued_pair_load(list.i, list.j, p.body, fn), p.body, plates) * (1 / V);
    const Mat3 gs = glued_virial(p.pos, glued_pair_load(list.i, list.j, p.body, fs), p.body, plates) * (1 / V);
    sln += gn;
    sls += gs;
    sc += gn * -1.0;
    sc += gs * -1.0;
    const auto& D = v.get<P::lub_rate>();
    for (double d : D) {
      max_dtD = std::max(max_dtD, d * clock.dt);
      mean_dtD += d * clock.dt / double(D.size());
    }
  }
  // DEM-PFV: the fluid virial of the pore pressures (Love form of sum_k x_k (x) F_k^fluid, periodic) over V,
  // and the pore pressure (volume-weighted mean, extremes, at the bottom plate) at the last solve.
  Mat3 sf;
  double p_mean = 0, p_min = 0, p_max = 0, p_bottom = 0;
  PoreFlow::Balance bal;  // mass balance of the last solve (flow/pore_flow.hpp): round-off, checked per row
  double max_dt_D_fluid = 0;
  if (set.fluid_coupling && v.get<key::fluid::network>().flow) {
    const PoreFlow& fl = *v.get<key::fluid::network>().flow;
    max_dt_D_fluid = v.get<key::fluid::network>().max_dt_D;
    sf = fl.virial() * (1 / V);
    p_mean = fl.mean_pressure();
    p_bottom = fl.bottom_pressure();
    bal = fl.balance();
    const auto pr = fl.pressure();
    if (!pr.empty()) {
      p_min = *std::min_element(pr.begin(), pr.end());
      p_max = *std::max_element(pr.begin(), pr.end());
    }
  }
  long contacts = 0;
  for (uint8_t k : v.get<Q::contact>()) contacts += k;
  // The suspending fluid's own stress 2 eta E (Batchelor 1970, J. Fluid Mech. 41:545: the bulk stress of a
  // suspension is -p I + 2 eta E + the particle stresslets, E the mean rate of strain of the whole volume, no
  // (1 - phi) factor). In simple shear its xy part is eta gammadot, uniform, with no net force on a sphere and no
  // normal part, so it changes no dynamics: it is a stress part and the fluid's traction on the top plate.
  const double gammadot = H > 0 ? (plates[1].vel.x - plates[0].vel.x) / H : 0;
  const double s_visc = set.fluid_viscous_stress ? set.viscosity * gammadot : 0;
  const double Tx = -plates[1].force.x / S + s_visc, Ty = plates[1].force.y / S;
  const std::pair<const char*, double> row[] = {
      {"strain", clock.strain},
      {"H", H},
      // the shear rate actually run: with shear.rate_control = "velocity" the plates keep the speed set at the
      // start of the shear, so a packing that dilates is sheared slower than shear.shear_rate (summary.json:
      // shear_rate_run, I_run, Iv_run); with "rate" it is shear.shear_rate to round-off
      {"shear_rate", gammadot},
      {"T_x", Tx},
      {"T_y", Ty},
      {"mu", Ty != 0 ? Tx / Ty : 0},
      {"phi", solid_volume(p.radius) / V},
      // central half of the gap: away from the glued layers and the wall layering (Lees-Edwards: no walls,
      // the whole cell is bulk)
      {"phi_bulk",
       box.sheared()
           ? solid_volume(p.radius) / V
           : solid_volume_in_slab(p.pos, p.radius, plates[0].y + 0.25 * H, plates[1].y - 0.25 * H) / (0.5 * V)},
      {"sigma_xy", sc.m[0][1] + si.m[0][1] + sln.m[0][1] + sls.m[0][1] + sf.m[0][1] + s_visc},
      {"sigma_xy_contact", sc.m[0][1]},
      {"sigma_yy_contact", sc.m[1][1]},
      {"sigma_xx_contact", sc.m[0][0]},
      {"sigma_zz_contact", sc.m[2][2]},
      {"sigma_xy_inertial", si.m[0][1]},
      {"sigma_xy_lub_normal", sln.m[0][1]},
      {"sigma_xy_lub_shear", sls.m[0][1]},
      {"sigma_yy_lub_normal", sln.m[1][1]},
      {"sigma_yy_lub_shear", sls.m[1][1]},
      {"max_dt_D", max_dtD},
      {"mean_dt_D", mean_dtD},
      {"lub_iterations", set.lubrication ? c.work.lub.mean_iterations_since_last() : 0.0},
      {"kinetic_energy", kinetic_energy(p)},
      {"coordination", 2.0 * double(contacts) / double(p.size())},  // mean contacts per sphere
      {"contacts", double(contacts)},
  };
  const std::pair<const char*, double> fluid_row[] = {
      {"sigma_xy_fluid", sf.m[0][1]},     {"sigma_yy_fluid", sf.m[1][1]},  {"pore_pressure", p_mean},
      {"pore_pressure_min", p_min},       {"pore_pressure_max", p_max},    {"pore_pressure_bottom", p_bottom},
      {"max_dt_D_fluid", max_dt_D_fluid}, {"flow_balance_pore", bal.pore}, {"flow_balance_total", bal.total},
  };
  Observables& obs = v.get<key::observables>();
  obs.step.push_back(clock.step);
  obs.time.push_back(clock.time);
  auto record = [&](std::span<const std::pair<const char*, double>> r) {
    for (const auto& [n, x] : r) {
      obs.values[n].push_back(x);
      if (c.out) c.out->observe(n, clock.step, clock.time, x);
    }
  };
  record(row);
  if (set.fluid_coupling) record(fluid_row);
  if (set.fluid_viscous_stress) {
    const std::pair<const char*, double> visc[] = {{"sigma_xy_fluid_viscous", s_visc}};
    record(visc);
  }
  record_energy(v, c);
}

}  // namespace densus
