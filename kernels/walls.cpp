#include "kernels/walls.hpp"

#include <tbb/parallel_for.h>

#include "kernels/grain.hpp"

namespace densus {

void wall_forces(const ContactParams& par, const Plate plates[2], std::span<const Vec3> pos, std::span<const Vec3> vel,
                 std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                 WallContacts& walls) {
  parallel_for_each(pos.size(), particle_grain, [&](std::size_t k) {
    for (int w = 0; w < 2; ++w) {
      const double r = radius[k];
      // n points from the sphere to the plate.
      const Vec3 n = w == 0 ? Vec3{0, -1, 0} : Vec3{0, 1, 0};
      const double h = w == 0 ? pos[k].y - plates[0].y - r : plates[1].y - pos[k].y - r;
      const double eps = par.roughness * r;
      walls.gap[w][k] = h;
      if (body[k] != uint8_t(Body::free) || h >= eps) {
        walls.spring[w][k] = walls.force[w][k] = walls.torque[w][k] = {};
        continue;
      }
      const double kn = par.kn_over_r * 2 * r;
      const double fn = kn * (eps - h);
      const double b = r + h;
      const Vec3 vrel = plates[w].vel - vel[k] - cross(omega[k] * b, n);
      const Vec3 vt = vrel - n * dot(vrel, n);
      Vec3 s = walls.spring[w][k] + vt * (par.ks_ratio * kn * par.dt);
      const double cap = par.tan_phi * fn;
      if (norm2(s) > cap * cap) s *= cap / norm(s);
      walls.spring[w][k] = s;
      walls.force[w][k] = s - n * fn;
      walls.torque[w][k] = cross(n * b, s);
    }
  });
}

}  // namespace densus
