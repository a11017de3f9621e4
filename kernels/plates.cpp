#include "kernels/plates.hpp"
#include "ecs/components/particles.hpp"

#include "kernels/grain.hpp"

namespace densus {

void plate_forces(std::span<const Vec3> force, std::span<const uint8_t> body, const WallContacts& walls,
                  Plate plates[2]) {
  struct Two {
    Vec3 f[2];
  };
  // Pieces of reduce_grain particles in a fixed tree: the same bits on any thread count (a system of at most
  // reduce_grain particles is one piece, summed in index order); parallel from N = 4096 up.
  const Two sum = fixed_reduce(
      force.size(), reduce_grain, Two{},
      [&](std::size_t b, std::size_t e, Two s) {
        for (std::size_t k = b; k < e; ++k) {
          if (body[k] == uint8_t(Body::free)) {
            s.f[0] -= walls.force[0][k];
            s.f[1] -= walls.force[1][k];
          } else {
            s.f[body[k] - 1] += force[k];
          }
        }
        return s;
      },
      [](const Two& a, const Two& b) {
        return Two{{a.f[0] + b.f[0], a.f[1] + b.f[1]}};
      });
  plates[0].force = sum.f[0];
  plates[1].force = sum.f[1];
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
