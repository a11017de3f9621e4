#include "kernels/plates.hpp"

namespace densus {

void plate_forces(std::span<const Vec3> force, std::span<const uint8_t> body, const WallContacts& walls,
                  Plate plates[2]) {
  Vec3 f[2];
  for (std::size_t k = 0; k < force.size(); ++k) {
    if (body[k] == uint8_t(Body::free)) {
      f[0] -= walls.force[0][k];
      f[1] -= walls.force[1][k];
    } else {
      f[body[k] - 1] += force[k];
    }
  }
  plates[0].force = f[0];
  plates[1].force = f[1];
}

void glue_layers(std::span<const Vec3> pos, std::span<const double> radius, std::span<const double> mass,
                 const Plate plates[2], double roughness, double glue_gap, std::span<uint8_t> body,
                 double glued_mass[2]) {
  glued_mass[0] = glued_mass[1] = 0;
  for (std::size_t k = 0; k < pos.size(); ++k) {
    if (glue_gap < 0) continue;
    const double hb = pos[k].y - plates[0].y - radius[k];
    const double ht = plates[1].y - pos[k].y - radius[k];
    const double reach = (roughness + glue_gap) * radius[k];  // the contact range plus a margin
    if (hb < reach)
      body[k] = uint8_t(Body::bottom);
    else if (ht < reach)
      body[k] = uint8_t(Body::top);
    if (body[k] != uint8_t(Body::free)) glued_mass[body[k] - 1] += mass[k];
  }
}

}  // namespace densus
