// Throat geometry (flow/pore_geometry.cpp) against Monte Carlo integration over the throat region: fluid
// area, per-sphere wetted surface, fluid volume and hydraulic radius, for throats whose centre segment
// x_i x_j crosses the facet, passes beside it (flat cells, power centres outside their cell), and for a plate
// corner. The region is the chain of tetrahedra (q_e, q_e+1, x_i, x_j) around the axis x_i x_j (Chareyre et al.
// 2012); where the segment crosses the facet it is the double pyramid (facet, x_i) + (facet, x_j), sampled as
// such. The spheres are small enough that each lies in the tetrahedra incident to it, so the sampled
// integrals are the exact ones of the method. Sampling error: below 0.2 % at 1e6 points; tolerance 1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "flow/pore_geometry.hpp"

using namespace densus;

namespace {

struct Sampler {
  std::mt19937_64 rng{12345};
  std::uniform_real_distribution<double> u{0.0, 1.0};
  std::normal_distribution<double> g{0.0, 1.0};
  // Uniform in the tetrahedron: Dirichlet(1, 1, 1, 1) barycentric weights.
  Vec3 in_tetra(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    double w[4], s = 0;
    for (double& x : w) s += (x = -std::log(1 - u(rng)));
    return (a * w[0] + b * w[1] + c * w[2] + d * w[3]) / s;
  }
  Vec3 in_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
    double s = u(rng), t = u(rng);
    if (s + t > 1) s = 1 - s, t = 1 - t;
    return a + (b - a) * s + (c - a) * t;
  }
  Vec3 on_sphere(const Vec3& c, double r) {
    const Vec3 v{g(rng), g(rng), g(rng)};
    return c + v * (r / norm(v));
  }
};

double volume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return std::abs(dot(cross(b - a, c - a), d - a)) / 6;
}
bool in_tetra(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double v = dot(cross(b - a, c - a), d - a);
  const double s[4] = {dot(cross(b - p, c - p), d - p), dot(cross(p - a, c - a), d - a), dot(cross(b - a, p - a), d - a),
                       dot(cross(b - a, c - a), p - a)};
  for (double x : s)
    if (x * v < 0) return false;
  return true;
}

struct Sphere {
  Vec3 c;
  double r;
};

// Monte Carlo integrals of one throat: the region is a list of tetrahedra (counted with multiplicity).
struct Integrals {
  double fluid_volume = 0;
  std::vector<double> wetted;  // per sphere
};
Integrals integrate(const std::vector<std::array<Vec3, 4>>& tets, const std::vector<Sphere>& spheres, Sampler& s,
                    int n = 1000000) {
  Integrals out;
  for (const auto& t : tets) {
    int inside = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3 p = s.in_tetra(t[0], t[1], t[2], t[3]);
      for (const auto& sp : spheres)
        if (norm2(p - sp.c) < sp.r * sp.r) {
          ++inside;
          break;
        }
    }
    out.fluid_volume += volume(t[0], t[1], t[2], t[3]) * (1 - double(inside) / n);
  }
  for (const auto& sp : spheres) {
    int hits = 0;
    for (int k = 0; k < n; ++k) {
      const Vec3 p = s.on_sphere(sp.c, sp.r);
      for (const auto& t : tets) hits += in_tetra(p, t[0], t[1], t[2], t[3]);
    }
    out.wetted.push_back(4 * M_PI * sp.r * sp.r * double(hits) / n);
  }
  return out;
}

// Fluid area of a triangle: the part outside every sphere's disk in the facet plane.
double fluid_area(const Vec3& a, const Vec3& b, const Vec3& c, const std::vector<Sphere>& disks, Sampler& s,
                  int n = 1000000) {
  int out = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3 p = s.in_triangle(a, b, c);
    bool wet = true;
    for (const auto& d : disks) wet = wet && norm2(p - d.c) >= d.r * d.r;
    out += wet;
  }
  return norm(cross(b - a, c - a)) / 2 * double(out) / n;
}

const double wall[2] = {0.0, 10.0};
const SlotPlates no_plates = {-1, -1, -1, -1};

// A sphere facet (slots 0, 1, 2; slot 3 is the cell's own opposite vertex) seen from two pore centres.
void check_sphere_facet(const Vec3& ci, const Vec3& cj, bool crossing) {
  const std::array<Vec3, 4> x = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0.4, 0.9, 0}, Vec3{0.4, 0.3, 0.8}};
  const std::array<double, 4> r = {0.25, 0.22, 0.2, 0.3};
  const ThroatGeometry g = throat_geometry(x, r, no_plates, wall, 3, ci, cj);
  // Does the segment cross the facet (z = 0) inside the triangle? The case must be what the test says.
  const double t = ci.z / (ci.z - cj.z);
  const Vec3 hit = ci + (cj - ci) * t;
  const Vec3 w1 = cross(x[1] - x[0], hit - x[0]), w2 = cross(x[2] - x[1], hit - x[1]), w3 = cross(x[0] - x[2], hit - x[2]);
  ASSERT_EQ(t > 0 && t < 1 && w1.z > 0 && w2.z > 0 && w3.z > 0, crossing);

  std::vector<std::array<Vec3, 4>> tets;
  if (crossing)  // the double pyramid, independent of the split around the axis
    tets = {{x[0], x[1], x[2], ci}, {x[0], x[1], x[2], cj}};
  else
    for (int e = 0; e < 3; ++e) tets.push_back({x[std::size_t(e)], x[std::size_t((e + 1) % 3)], ci, cj});
  std::vector<Sphere> spheres;
  for (int k = 0; k < 3; ++k) spheres.push_back({x[std::size_t(k)], r[std::size_t(k)]});
  Sampler s;
  const Integrals mc = integrate(tets, spheres, s);
  // Non-crossing: the chain's signed volume |S.(x_i - x_j)|/3, minus the sampled solid of each tetrahedron.
  double fluid_volume = mc.fluid_volume;
  if (!crossing) {
    double tet_volume = 0;
    for (const auto& tt : tets) tet_volume += volume(tt[0], tt[1], tt[2], tt[3]);
    fluid_volume -= tet_volume - std::abs(dot(cross(x[1] - x[0], x[2] - x[0]), ci - cj)) / 6;
  }
  double wetted_total = 0;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(g.solid[std::size_t(k)] / mc.wetted[std::size_t(k)], 1.0, 0.01) << "sphere " << k;
    wetted_total += mc.wetted[std::size_t(k)];
  }
  EXPECT_NEAR(g.hydraulic_radius / (fluid_volume / wetted_total), 1.0, 0.01);
  EXPECT_NEAR(g.fluid_area / fluid_area(x[0], x[1], x[2], spheres, s), 1.0, 0.01);
}

}  // namespace

TEST(ThroatGeometry, SegmentCrossingTheFacet) {
  check_sphere_facet({0.45, 0.3, 0.35}, {0.4, 0.35, -0.4}, true);
}

// Power centres both beside the facet: the split by the two pyramids (facet, x_i) and (facet, x_j) counted
// sectors outside the region there, and gave 5-100x smaller conductances than the reference method.
TEST(ThroatGeometry, SegmentBesideTheFacet) {
  check_sphere_facet({1.1, 0.7, 0.3}, {1.0, 0.8, -0.35}, false);
  check_sphere_facet({-0.3, 0.5, 0.02}, {-0.25, 0.45, -0.6}, false);
}

// A throat with a plate corner: the quad a, b, b', a' down to the plate plane y = 0, both power centres on the
// plane. The plate's wetted part is the flat quadrilateral (a', x_i, b', x_j) on the plane.
TEST(ThroatGeometry, PlateCorner) {
  const std::array<Vec3, 4> x = {Vec3{0, 0.3, 0}, Vec3{1, 0.35, 0.1}, Vec3{0.5, -5, 0.2}, Vec3{0.5, 0.6, 0.7}};
  const std::array<double, 4> r = {0.2, 0.25, 0, 0.3};
  const SlotPlates pl = {-1, -1, 0, -1};
  const Vec3 ci{0.5, 0, 0.4}, cj{0.45, 0, -0.35};
  const ThroatGeometry g = throat_geometry(x, r, pl, wall, 3, ci, cj);
  const Vec3 a = x[0], b = x[1], bp{b.x, 0, b.z}, ap{a.x, 0, a.z};
  const std::vector<std::array<Vec3, 4>> tets = {{a, b, ci, cj}, {b, bp, ci, cj}, {ap, a, ci, cj}};
  Sampler s;
  const Integrals mc = integrate(tets, {{a, r[0]}, {b, r[1]}}, s);
  // The flat quadrilateral on the plane, sampled in its bounding box.
  const double x0 = -0.1, x1 = 1.1, z0 = -0.5, z1 = 0.5;
  int in = 0;
  const int n = 1000000;
  for (int k = 0; k < n; ++k) {
    const Vec3 p{x0 + (x1 - x0) * s.u(s.rng), 0, z0 + (z1 - z0) * s.u(s.rng)};
    const Vec3 q[4] = {ap, ci, bp, cj};
    bool inside = true;
    for (int e = 0; e < 4; ++e) inside = inside && cross(q[(e + 1) % 4] - q[e], p - q[e]).y >= 0;
    bool inside_rev = true;
    for (int e = 0; e < 4; ++e) inside_rev = inside_rev && cross(q[(e + 1) % 4] - q[e], p - q[e]).y <= 0;
    in += inside || inside_rev;
  }
  const double plate_area = (x1 - x0) * (z1 - z0) * double(in) / n;
  EXPECT_NEAR(g.solid[0] / mc.wetted[0], 1.0, 0.01);
  EXPECT_NEAR(g.solid[1] / mc.wetted[1], 1.0, 0.01);
  EXPECT_NEAR(g.solid[2] / plate_area, 1.0, 0.01);
  const double wetted = mc.wetted[0] + mc.wetted[1] + plate_area;
  EXPECT_NEAR(g.hydraulic_radius / (mc.fluid_volume / wetted), 1.0, 0.01);
  // The quad's fluid area: two triangles, the spheres' disks cut by the facet plane.
  const std::vector<Sphere> disks = {{a, r[0]}, {b, r[1]}};
  const double af = fluid_area(a, b, bp, disks, s) + fluid_area(a, bp, ap, disks, s);
  EXPECT_NEAR(g.fluid_area / af, 1.0, 0.01);
}

// A large sphere whose disk crosses the opposite edge of the facet: its cut is the sector minus the circular
// segment beyond that edge.
TEST(ThroatGeometry, DiskBeyondTheOppositeEdge) {
  const std::array<Vec3, 4> x = {Vec3{0, 0, 0}, Vec3{1, 0, 0}, Vec3{0.2, 0.8, 0}, Vec3{0.4, 0.3, 0.8}};
  const std::array<double, 4> r = {0.8, 0.01, 0.005, 0.1};
  const ThroatGeometry g = throat_geometry(x, r, no_plates, wall, 3, {0.4, 0.3, 0.3}, {0.4, 0.3, -0.3});
  Sampler s;
  const double af = fluid_area(x[0], x[1], x[2], {{x[0], r[0]}, {x[1], r[1]}, {x[2], r[2]}}, s);
  EXPECT_NEAR(g.fluid_area / af, 1.0, 0.01);
  // Without the segment correction the cut would exceed the sampled one by the segment's area.
  const double theta = std::atan2(norm(cross(x[1], x[2])), dot(x[1], x[2]));
  EXPECT_GT(0.5 * r[0] * r[0] * theta - (norm(cross(x[1], x[2])) / 2 - af), 0.01);
}
