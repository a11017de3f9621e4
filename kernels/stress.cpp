#include "kernels/stress.hpp"
#include "ecs/components/particles.hpp"

#include <cmath>

namespace densus {

Mat3 pair_virial(std::span<const Vec3> force, std::span<const Vec3> branch) {
  Mat3 s;
  for (std::size_t p = 0; p < force.size(); ++p) s.add_outer(force[p], branch[p]);
  return s;
}

Mat3 plate_virial(std::span<const Vec3> pos, std::span<const Vec3> force, std::span<const uint8_t> body,
                  const WallContacts& walls, std::span<const double> radius, const Plate plates[2]) {
  Mat3 s;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (body[k] == uint8_t(Body::free)) {
      for (int w = 0; w < 2; ++w) {
        if (walls.force[w][k] == Vec3{}) continue;
        const Vec3 n = w == 0 ? Vec3{0, -1, 0} : Vec3{0, 1, 0};
        s.add_outer(walls.force[w][k], n * (radius[k] + walls.gap[w][k]));
      }
    } else {
      s.add_outer(force[k], Vec3{0, pos[k].y - plates[body[k] - 1].y, 0});
    }
  }
  return s;
}

std::vector<Vec3> glued_pair_load(std::span<const uint32_t> pi, std::span<const uint32_t> pj,
                                  std::span<const uint8_t> body, std::span<const Vec3> force_on_i) {
  std::vector<Vec3> load(body.size());
  if (force_on_i.size() != pi.size()) return load;  // a dry table has no lubrication fields
  const auto free = uint8_t(Body::free);
  for (std::size_t p = 0; p < pi.size(); ++p) {
    if (body[pi[p]] != free) load[pi[p]] += force_on_i[p];
    if (body[pj[p]] != free) load[pj[p]] -= force_on_i[p];
  }
  return load;
}

Mat3 glued_virial(std::span<const Vec3> pos, std::span<const Vec3> load, std::span<const uint8_t> body,
                  const Plate plates[2]) {
  Mat3 s;
  for (std::size_t k = 0; k < pos.size(); ++k)
    if (body[k] != uint8_t(Body::free)) s.add_outer(load[k], Vec3{0, pos[k].y - plates[body[k] - 1].y, 0});
  return s;
}

Mat3 inertial_virial(std::span<const Vec3> pos, std::span<const Vec3> vel, std::span<const double> mass,
                     std::span<const uint8_t> body, const Plate plates[2]) {
  Mat3 s;
  const double H = plates[1].y - plates[0].y;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (body[k] != uint8_t(Body::free)) continue;
    const double t = (pos[k].y - plates[0].y) / H;
    const Vec3 u = plates[0].vel * (1 - t) + plates[1].vel * t;
    const Vec3 v = vel[k] - Vec3{u.x, 0, u.z};
    s.add_outer(v * (-mass[k]), v);
  }
  return s;
}

double solid_volume(std::span<const double> radius) {
  double v = 0;
  for (double r : radius) v += 4.0 / 3.0 * M_PI * r * r * r;
  return v;
}

double solid_volume_in_slab(std::span<const Vec3> pos, std::span<const double> radius, double y0, double y1) {
  double v = 0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const double r = radius[k], lo = std::max(y0 - pos[k].y, -r), hi = std::min(y1 - pos[k].y, r);
    if (hi <= lo) continue;
    // integral of pi (r^2 - u^2) du from lo to hi
    v += M_PI * (r * r * (hi - lo) - (hi * hi * hi - lo * lo * lo) / 3);
  }
  return v;
}

}  // namespace densus
