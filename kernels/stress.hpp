// Bulk stress (docs/model.md section 7, paper eq. 17), tension-positive: sigma = (1/V) sum f_on_i (x) l
// over pairs (l = x_j - x_i), so a confined sample has sigma_yy ~ -T_y and positive shear gives
// sigma_xy ~ +T_x. Plates count as partners: the plane contacts of free spheres and the holding
// force on glued spheres (the opposite of their net force), with the branch from the plate plane
// to the sphere centre; with them the volume average matches the boundary traction exactly in
// steady state.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/components/plates.hpp"

namespace densus {

struct Mat3 {
  double m[3][3] = {};
  Mat3& operator+=(const Mat3& o) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m[a][b] += o.m[a][b];
    return *this;
  }
  Mat3 operator*(double s) const {
    Mat3 r = *this;
    for (auto& row : r.m)
      for (double& v : row) v *= s;
    return r;
  }
  void add_outer(const Vec3& f, const Vec3& l) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) m[a][b] += f[a] * l[b];
  }
};

// sum over pairs of force_on_i (x) branch (not divided by V)
Mat3 pair_virial(std::span<const Vec3> force, std::span<const Vec3> branch);
// plane contacts of free spheres and the holding forces of glued spheres (their whole net force; the
// lubrication share of it is moved by glued_virial, docs/choices.md "Stress")
Mat3 plate_virial(std::span<const Vec3> pos, std::span<const Vec3> force, std::span<const uint8_t> body,
                  const WallContacts& walls, std::span<const double> radius, const Plate plates[2]);
// The lubrication force each glued sphere receives from its partners: f (on i) added to i, -f to j, in
// pair order (one pass, the same bits on any thread count). Free spheres get 0. The plate holds a glued
// sphere against this load too; docs/choices.md counts that share of the holding force as lubrication.
std::vector<Vec3> glued_pair_load(std::span<const uint32_t> pi, std::span<const uint32_t> pj,
                                  std::span<const uint8_t> body, std::span<const Vec3> force_on_i);
// sum over glued spheres k of load_k (x) (0, y_k - y_plate, 0): the holding of that load by the plate,
// with the same branch and sign as the holding term of plate_virial.
Mat3 glued_virial(std::span<const Vec3> pos, std::span<const Vec3> load, std::span<const uint8_t> body,
                  const Plate plates[2]);
// -(sum m v' (x) v'), v' the velocity about the affine profile between the plates (free spheres)
Mat3 inertial_virial(std::span<const Vec3> pos, std::span<const Vec3> vel, std::span<const double> mass,
                     std::span<const uint8_t> body, const Plate plates[2]);

double solid_volume(std::span<const double> radius);
// Solid volume inside the slab y0 <= y <= y1 (exact sphere-slab intersections), for the bulk
// solid fraction away from the plates' layering.
double solid_volume_in_slab(std::span<const Vec3> pos, std::span<const double> radius, double y0, double y1);

}  // namespace densus
