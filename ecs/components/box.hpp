// The periodic cell (a component of the world: kernels take it by value).
#pragma once
#include <cmath>

#include "ecs/components/vec3.hpp"

namespace densus {

// The cell: periodic in x and z with lengths Lx, Lz; y bounded by the plates, or, in the Lees-Edwards
// mode (Ly > 0, shear.boundary = "lees_edwards"), periodic in y too with sheared images: the image of the
// cell at +Ly is shifted by le_offset along x and moves at +le_speed along x (Lees & Edwards, J. Phys. C 5
// (1972) 1921; Allen & Tildesley, Computer Simulation of Liquids, 2nd ed. 2017, chapter 11 (shear flow), the
// "sliding brick" boundaries; LAMMPS fix deform with remap v). Positions and velocities are lab-frame: a
// sphere leaving through y = Ly re-enters at y = 0 shifted by -le_offset with its x velocity lowered by
// le_speed.
struct Box {
  double Lx = 1, Lz = 1;
  double Ly = 0;         // > 0: Lees-Edwards (periodic in y); 0: plates bound y
  double le_offset = 0;  // x shift of the image at +Ly, in [0, Lx): gammadot Ly t mod Lx
  double le_speed = 0;   // x velocity of the image at +Ly relative to the cell: V = gammadot Ly
  bool sheared() const { return Ly > 0; }
  // Differences of wrapped positions lie in (-L, L): one conditional shift, no division (the general
  // case, for arbitrary vectors, falls back to rounding).
  static double image(double d, double L) {
    if (d > 0.5 * L) {
      d -= L;
      if (d > 0.5 * L) d -= L * std::nearbyint(d / L);
    } else if (d < -0.5 * L) {
      d += L;
      if (d < -0.5 * L) d -= L * std::nearbyint(d / L);
    }
    return d;
  }
  // Lees-Edwards: the number of y periods k taken off a raw difference d = x_j - x_i; the image used is
  // x_j - k (le_offset, Ly, 0), moving at v_j - k le_speed x (0 without Lees-Edwards).
  int y_periods(double dy) const { return sheared() ? int(std::nearbyint(dy / Ly)) : 0; }
  // Minimum image of a raw difference d = x_j - x_i (the y images first, their x shift, then x and z).
  Vec3 min_image(Vec3 d) const {
    if (sheared()) {
      const double k = std::nearbyint(d.y / Ly);
      d.y -= k * Ly;
      d.x -= k * le_offset;
    }
    d.x = image(d.x, Lx);
    d.z = image(d.z, Lz);
    return d;
  }
  // x velocity to add to v_j - v_i for the image min_image chose (raw difference d): -k le_speed.
  double image_vx(const Vec3& d) const { return -y_periods(d.y) * le_speed; }
  Vec3 wrap(Vec3 p) const {
    if (sheared()) {
      const double k = std::floor(p.y / Ly);
      p.y -= k * Ly;
      p.x -= k * le_offset;
    }
    p.x -= Lx * std::floor(p.x / Lx);
    p.z -= Lz * std::floor(p.z / Lz);
    return p;
  }
  // Wrap a moving sphere (Lees-Edwards): position into the cell and its x velocity with the image it
  // came from (remap v).
  void wrap_sheared(Vec3& p, Vec3& v) const {
    const double k = std::floor(p.y / Ly);
    if (k != 0) {
      p.y -= k * Ly;
      p.x -= k * le_offset;
      v.x -= k * le_speed;
    }
    p.x -= Lx * std::floor(p.x / Lx);
    p.z -= Lz * std::floor(p.z / Lz);
  }
};

}  // namespace densus
