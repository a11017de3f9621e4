#include "kernels/walls.hpp"

#include "ecs/components/particles.hpp"

#include "kernels/grain.hpp"

namespace densus {

// Most spheres touch neither plate: for them only the gap is written, and the spring, force and
// torque are zeroed once, when the contact ends (a sphere away from the plates already holds zeros),
// instead of 3 x 24 bytes per plate per step. Nor are its spring and force read: a sphere whose last gap
// was at least eps holds zeros (this loop zeroed them when it saw that gap, and the reorder, the restart and
// the shear start carry gap and state together), so only a last gap under eps asks whether a contact ended;
// the slip work of the step a contact ended is cleared the step after (slip != 0).
void wall_forces(const ContactParams& par, const Plate plates[2], std::span<const Vec3> pos, std::span<const Vec3> vel,
                 std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                 WallContacts& walls) {
  for (auto& s : walls.slip)  // per-step values: sized here for a state restored or built without them
    if (s.size() != pos.size()) s.assign(pos.size(), 0.0);
  parallel_ranges(pos.size(), particle_grain_for(pos.size()), [&](std::size_t begin, std::size_t end) {
    for (int w = 0; w < 2; ++w) {
      // n points from the sphere to the plate.
      const Vec3 n = w == 0 ? Vec3{0, -1, 0} : Vec3{0, 1, 0};
      const double yp = plates[w].y;
      const Vec3 vp = plates[w].vel;
      Vec3* spring = walls.spring[w].data();
      Vec3* force = walls.force[w].data();
      Vec3* torque = walls.torque[w].data();
      double* gap = walls.gap[w].data();
      double* slip = walls.slip[w].data();
      for (std::size_t k = begin; k < end; ++k) {
        const double r = radius[k];
        const double h = w == 0 ? pos[k].y - yp - r : yp - pos[k].y - r;
        const double eps = par.roughness * r;
        const bool near = gap[k] < eps;  // the last step's gap: spring and force may be nonzero only then
        gap[k] = h;
        const double kn = par.kn_over_r * 2 * r;
        const double ks = par.ks_ratio * kn;
        if (body[k] != uint8_t(Body::free) || h >= eps) {
          if ((near && (!(spring[k] == Vec3{}) || !(force[k] == Vec3{}))) || slip[k] != 0) {
            // the contact opened: its spring's stored energy is lost (energy budget, kernels/energy.hpp)
            slip[k] = ks > 0 ? norm2(spring[k]) / (2 * ks) : 0;
            spring[k] = force[k] = torque[k] = {};
          }
          continue;
        }
        const double fn = kn * (eps - h);
        const double b = r + h;
        const Vec3 vrel = vp - vel[k] - cross(omega[k] * b, n);
        const Vec3 vt = vrel - n * dot(vrel, n);
        Vec3 s = spring[k] + vt * (ks * par.dt);
        const double cap = par.tan_phi * fn;
        slip[k] = 0;
        if (norm2(s) > cap * cap) {
          const Vec3 trial = s;
          s *= cap / norm(s);
          slip[k] = slip_dissipation(spring[k], trial, s, ks);
        }
        spring[k] = s;
        force[k] = s - n * fn;
        torque[k] = cross(n * b, s);
      }
    }
  });
}

}  // namespace densus
