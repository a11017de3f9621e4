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

extern const System lees_edwards{
    "lees_edwards",
    {"particles.pos",
     "particles.vel",
     "particles.mass",
     "particles.body",
     "pairs.f_contact",
     "pairs.branch",
     {"pairs.f_lub_normal", lubricated},
     {"pairs.f_lub_shear", lubricated},
     "box",
     "plates",
     "clock"},
    {"particles.pos", "box", "box.lees_edwards", "plates"},
    [](const Settings& s) { return s.lees_edwards; },
    [](Context& c) {
      World& w = c.world;
      const Settings& s = c.settings;
      Box& b = w.box;
      const double S = b.Lx * b.Lz, V = S * b.Ly;
      // the stress of observe.cpp: contact + lubrication + kinetic (same bits as its sums need not hold)
      VirialXyYy v = virial_xy_yy(w.pairs.f_contact, w.pairs.branch);
      if (s.lubrication && w.phase == Phase::shear)
        for (const auto* f : {&w.pairs.f_lub_normal, &w.pairs.f_lub_shear}) {
          const VirialXyYy l = virial_xy_yy(*f, w.pairs.branch);
          v.xy += l.xy;
          v.yy += l.yy;
        }
      const Mat3 kin = inertial_virial(w.p.pos, w.p.vel, w.p.mass, w.p.body, w.plates);
      const double sxy = (v.xy + kin.m[0][1]) / V, syy = (v.yy + kin.m[1][1]) / V;
      w.plates[1].force = {-sxy * S, -syy * S, 0};
      const double e = le_stress_error(-syy, s.normal_stress);
      double rate = 0;  // dL_y/dt
      if (w.phase == Phase::prepare)
        rate = s.prepare_plate_speed * e;
      else if (s.servo)
        rate = b.Ly * s.le_servo_rate * s.shear_rate * e;
      if (rate != 0) {
        const double Ly = b.Ly + rate * w.dt;
        le_remap_y(w.p.pos, Ly / b.Ly);
        b.Ly = Ly;
        w.plates[1].y = Ly;
      }
      // shear.rate_control = "rate": the images move at V = gammadot L_y with the L_y of the end of this step
      // (the faces' records with them), as the plates do in the plate cell (kernels/plates.hpp hold_shear_rate).
      if (s.hold_rate && w.phase == Phase::shear) {
        b.le_speed = w.plate_speed = s.shear_rate * b.Ly;
        w.plates[0].vel.x = -0.5 * b.le_speed;
        w.plates[1].vel.x = 0.5 * b.le_speed;
      }
      if (w.phase == Phase::shear) b.le_offset = le_advance_offset(b.le_offset, b.le_speed, w.dt, b.Lx);
    },
};

}  // namespace densus::systems
