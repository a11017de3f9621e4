// Sphere-plate contacts: the same contact law against the planes y = y_bottom and y = y_top,
// the plate taken as a sphere of infinite radius (k_n = kn_over_r * 2 a_k, eps = roughness * a_k).
// Only free spheres touch the planes; glued ones move with their plate.
#pragma once
#include <cstdint>
#include <span>

#include "ecs/components/plates.hpp"
#include "kernels/contact.hpp"

namespace densus {

void wall_forces(const ContactParams& par, const Plate plates[2], std::span<const Vec3> pos, std::span<const Vec3> vel,
                 std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                 WallContacts& walls);

}  // namespace densus
