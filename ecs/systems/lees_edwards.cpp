// The Lees-Edwards cell (shear.boundary = "lees_edwards", in place of the plates system): the measured
// stress of the whole cell, the height servo with its affine remap, and the advance of the image offset
// (kernels/lees_edwards.hpp). The cell is described with the plate records as its two y faces: plates[0]
// at y = 0 and plates[1] at y = L_y moving at -V/2 and +V/2 in x (the images' velocities, for the kinetic
// stress and the strain), no glued spheres and no plane contacts; plates[1].force holds (-sigma_xy,
// -sigma_yy) S, so T_x, T_y, mu and the preparation's at-rest test read as in the plate cell.
#include "ecs/schedule.hpp"
#include "kernels/lees_edwards.hpp"
#include "kernels/stress.hpp"

namespace densus::systems {
namespace {
namespace P = key::particles;
namespace Q = key::pairs;

using LeesEdwardsView = View<Reads<P::vel, P::mass, P::body, Q::f_contact, Q::branch, If<lubricated, Q::f_lub_normal>,
                                   If<lubricated, Q::f_lub_shear>>,
                             Writes<P::pos, key::box, key::lees_edwards, key::plates, key::clock>>;

void run(LeesEdwardsView v, Step& c) {
  const Settings& s = c.settings;
  Box& b = v.get<key::lees_edwards>();
  auto& plates = v.get<key::plates>();
  auto clock = v.get<key::clock>();
  auto& pos = v.get<P::pos>();
  const double S = b.Lx * b.Lz, V = S * b.Ly;
  // the stress of observe.cpp: contact + lubrication + kinetic (same bits as its sums need not hold)
  const auto& branch = v.get<Q::branch>();
  VirialXyYy vir = virial_xy_yy(v.get<Q::f_contact>(), branch);
  if (s.lubrication && clock.phase == Phase::shear)
    for (const auto* f : {&v.get<Q::f_lub_normal>(), &v.get<Q::f_lub_shear>()}) {
      const VirialXyYy l = virial_xy_yy(*f, branch);
      vir.xy += l.xy;
      vir.yy += l.yy;
    }
  const Mat3 kin = inertial_virial(pos, v.get<P::vel>(), v.get<P::mass>(), v.get<P::body>(), plates);
  const double sxy = (vir.xy + kin.m[0][1]) / V, syy = (vir.yy + kin.m[1][1]) / V;
  plates[1].force = {-sxy * S, -syy * S, 0};
  const double e = le_stress_error(-syy, s.normal_stress);
  double rate = 0;  // dL_y/dt
  if (clock.phase == Phase::prepare)
    rate = s.prepare_plate_speed * e;
  else if (s.servo)
    rate = b.Ly * s.le_servo_rate * s.shear_rate * e;
  if (rate != 0) {
    const double Ly = b.Ly + rate * clock.dt;
    le_remap_y(pos, Ly / b.Ly);
    b.Ly = Ly;
    plates[1].y = Ly;
  }
  // shear.rate_control = "rate": the images move at V = gammadot L_y with the L_y of the end of this step
  // (the faces' records with them), as the plates do in the plate cell (kernels/plates.hpp hold_shear_rate).
  if (s.hold_rate && clock.phase == Phase::shear) {
    b.le_speed = clock.plate_speed = s.shear_rate * b.Ly;
    plates[0].vel.x = -0.5 * b.le_speed;
    plates[1].vel.x = 0.5 * b.le_speed;
  }
  if (clock.phase == Phase::shear) b.le_offset = le_advance_offset(b.le_offset, b.le_speed, clock.dt, b.Lx);
}
}  // namespace

extern const System lees_edwards = make_system<LeesEdwardsView>(
    "lees_edwards", [](const Settings& s) { return s.lees_edwards; }, run);

}  // namespace densus::systems
