#include "flow/pore_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace densus {

double solid_angle(const Vec3& o, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 u = a - o, v = b - o, w = c - o;
  const double lu = norm(u), lv = norm(v), lw = norm(w);
  const double num = std::abs(dot(u, cross(v, w)));
  const double den = lu * lv * lw + dot(u, v) * lw + dot(u, w) * lv + dot(v, w) * lu;
  if (num == 0 && den == 0) return 0;
  return 2 * std::atan2(num, den);
}

namespace {
int plate_count(const SlotPlates& plate) {
  int n = 0;
  for (int p : plate) n += p >= 0;
  return n;
}
Vec3 sphere_centroid(const std::array<Vec3, 4>& x, const SlotPlates& plate) {
  Vec3 s;
  int n = 0;
  for (int k = 0; k < 4; ++k)
    if (plate[std::size_t(k)] < 0) {
      s += x[std::size_t(k)];
      ++n;
    }
  return n ? s / double(n) : s;
}
}  // namespace

Vec3 plate_proxy(const std::array<Vec3, 4>& x, const SlotPlates& plate, int slot, const double wall[2]) {
  Vec3 c = sphere_centroid(x, plate);
  c.y = wall[plate[std::size_t(slot)]];
  return c;
}

double cell_volume(const std::array<Vec3, 4>& x, const SlotPlates& plate, const double wall[2],
                   std::array<Vec3, 4>* grad) {
  if (grad) grad->fill(Vec3{});
  const int np = plate_count(plate);
  if (np == 0) {
    for (int k = 0; k < 4 && grad; ++k) {
      const auto& t = kOpposite[k];
      (*grad)[std::size_t(k)] =
          cross(x[std::size_t(t[1])] - x[std::size_t(t[0])], x[std::size_t(t[2])] - x[std::size_t(t[0])]) / 6.0;
    }
    return dot(cross(x[1] - x[0], x[2] - x[0]), x[3] - x[0]) / 6.0;
  }
  if (np > 1) return 0;
  int P = 0;
  while (plate[std::size_t(P)] < 0) ++P;
  const auto& t = kOpposite[P];
  const Vec3 &a = x[std::size_t(t[0])], &b = x[std::size_t(t[1])], &c = x[std::size_t(t[2])];
  const double w = wall[plate[std::size_t(P)]];
  const double ny = (b.z - a.z) * (c.x - a.x) - (b.x - a.x) * (c.z - a.z);
  const double h = (a.y + b.y + c.y) / 3 - w;
  if (grad) {
    auto& g = *grad;
    const double s = -0.5 * h;
    g[std::size_t(t[0])] = {s * (c.z - b.z), -ny / 6, s * (b.x - c.x)};
    g[std::size_t(t[1])] = {s * -(c.z - a.z), -ny / 6, s * (c.x - a.x)};
    g[std::size_t(t[2])] = {s * (b.z - a.z), -ny / 6, s * -(b.x - a.x)};
    g[std::size_t(P)] = {0, 0.5 * ny, 0};
  }
  return -0.5 * ny * h;
}

Vec3 power_centre(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                  const double wall[2]) {
  const Vec3 fallback = sphere_centroid(x, plate);
  const int np = plate_count(plate);
  if (np == 0) {
    // 2 d_k . u = |d_k|^2 - r_k^2 + r_0^2 with u = centre - x_0, solved by Cramer's rule.
    const Vec3 d1 = x[1] - x[0], d2 = x[2] - x[0], d3 = x[3] - x[0];
    const double b1 = norm2(d1) - r[1] * r[1] + r[0] * r[0];
    const double b2 = norm2(d2) - r[2] * r[2] + r[0] * r[0];
    const double b3 = norm2(d3) - r[3] * r[3] + r[0] * r[0];
    const double det = dot(d1, cross(d2, d3));
    const double scale = std::max({norm2(d1), norm2(d2), norm2(d3)});
    if (!(std::abs(det) > 1e-10 * scale * std::sqrt(scale))) return fallback;
    const Vec3 u = (cross(d2, d3) * b1 + cross(d3, d1) * b2 + cross(d1, d2) * b3) / (2 * det);
    return finite(u) ? x[0] + u : fallback;
  }
  if (np > 1) {
    Vec3 c = fallback;
    c.y = 0.5 * (wall[0] + wall[1]);
    return c;
  }
  // One plate: the point of the plane y = w with equal power to the three spheres (2x2 system in x, z).
  int P = 0;
  while (plate[std::size_t(P)] < 0) ++P;
  const auto& t = kOpposite[P];
  const Vec3& a = x[std::size_t(t[0])];
  const double ra = r[std::size_t(t[0])], uy = wall[plate[std::size_t(P)]] - a.y;
  double m[2][2], rhs[2];
  for (int e = 0; e < 2; ++e) {
    const Vec3 d = x[std::size_t(t[e + 1])] - a;
    const double rb = r[std::size_t(t[e + 1])];
    m[e][0] = 2 * d.x;
    m[e][1] = 2 * d.z;
    rhs[e] = norm2(d) - rb * rb + ra * ra - 2 * d.y * uy;
  }
  const double det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  const double scale = std::max(m[0][0] * m[0][0] + m[0][1] * m[0][1], m[1][0] * m[1][0] + m[1][1] * m[1][1]);
  if (!(std::abs(det) > 1e-10 * scale)) return plate_proxy(x, plate, P, wall);
  const double ux = (rhs[0] * m[1][1] - rhs[1] * m[0][1]) / det;
  const double uz = (m[0][0] * rhs[1] - m[1][0] * rhs[0]) / det;
  const Vec3 c{a.x + ux, a.y + uy, a.z + uz};
  return finite(c) ? c : plate_proxy(x, plate, P, wall);
}

double cell_fluid_volume(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                         const double wall[2], double volume) {
  std::array<Vec3, 4> y = x;
  for (int k = 0; k < 4; ++k)
    if (plate[std::size_t(k)] >= 0) y[std::size_t(k)] = plate_proxy(x, plate, k, wall);
  double solid = 0;
  for (int k = 0; k < 4; ++k) {
    if (plate[std::size_t(k)] >= 0) continue;
    const auto& t = kOpposite[k];
    const double om = solid_angle(y[std::size_t(k)], y[std::size_t(t[0])], y[std::size_t(t[1])], y[std::size_t(t[2])]);
    solid += r[std::size_t(k)] * r[std::size_t(k)] * r[std::size_t(k)] * om / 3;
  }
  return std::max(std::abs(volume) - solid, 0.0);
}

ThroatGeometry throat_geometry(const std::array<Vec3, 4>& x, const std::array<double, 4>& r, const SlotPlates& plate,
                               const double wall[2], int opp, const Vec3& centre_i, const Vec3& centre_j) {
  ThroatGeometry g;
  g.length = norm(centre_i - centre_j);
  // The throat polygon: the facet triangle, or with one plate corner the quad a, b, b', a' down to the plane.
  Vec3 q[4];
  int tag[4];  // cell slot owning each polygon vertex
  double rq[4];
  int nq = 0, spheres[3], ns = 0, plate_slot = -1;
  for (int s : kOpposite[opp]) {
    if (plate[std::size_t(s)] >= 0) {
      if (plate_slot >= 0) return g;  // two plate corners: no throat (zero area, K clamped)
      plate_slot = s;
    } else {
      spheres[ns++] = s;
    }
  }
  for (int e = 0; e < ns; ++e) {
    q[nq] = x[std::size_t(spheres[e])];
    tag[nq] = spheres[e];
    rq[nq++] = r[std::size_t(spheres[e])];
  }
  if (plate_slot >= 0) {
    const double w = wall[plate[std::size_t(plate_slot)]];
    for (int e = ns - 1; e >= 0; --e) {
      q[nq] = x[std::size_t(spheres[e])];
      q[nq].y = w;
      tag[nq] = plate_slot;
      rq[nq++] = 0;
    }
  }
  Vec3 S;
  for (int e = 1; e + 1 < nq; ++e) S += cross(q[e] - q[0], q[e + 1] - q[0]) * 0.5;
  const Vec3 ref = plate[std::size_t(opp)] >= 0 ? plate_proxy(x, plate, opp, wall) : x[std::size_t(opp)];
  if (dot(S, ref - q[0]) < 0) S = -S;
  g.area = norm(S);
  if (!(g.area > 0)) return g;
  g.normal = S / g.area;
  g.projected_area = std::abs(S.y);

  // Cuts of the spheres in the facet: disk sectors 1/2 r^2 theta, minus the circular segment beyond an
  // opposite edge that the disk crosses (large sphere, or overlap), never negative.
  double cut_total = 0;
  for (int e = 0; e < nq; ++e) {
    if (rq[e] <= 0) continue;
    const Vec3 u = q[(e + nq - 1) % nq] - q[e], v = q[(e + 1) % nq] - q[e];
    double c = 0.5 * rq[e] * rq[e] * std::atan2(norm(cross(u, v)), dot(u, v));
    for (int f = 0; f < nq; ++f) {
      const int f1 = (f + 1) % nq;
      if (f == e || f1 == e) continue;
      const Vec3 d = q[f1] - q[f];
      const double t = dot(q[e] - q[f], d) / std::max(norm2(d), 1e-300);
      if (t <= 0 || t >= 1) continue;
      const double m = norm(q[e] - (q[f] + d * t));
      if (m < rq[e]) c -= rq[e] * rq[e] * std::acos(m / rq[e]) - m * std::sqrt(rq[e] * rq[e] - m * m);
    }
    c = std::max(c, 0.0);
    g.cut[std::size_t(tag[e])] += c;
    cut_total += c;
  }
  g.fluid_area = g.area - cut_total;

  // Hydraulic radius R_h = fluid volume / solid surface of the throat region (Chareyre et al. 2012, Transp.
  // Porous Media 94, section 2.2): the region is split into the tetrahedra (q_e, q_e+1, x_i, x_j) around the
  // axis between the two pore centres, one per polygon edge. Sphere e owns the sectors of the two tetrahedra
  // incident to it, r^3 Omega/3 and r^2 Omega with Omega the solid angle of (q_n, x_i, x_j) seen from q_e for
  // its two polygon neighbours q_n. The region's volume is |S . (x_i - x_j)|/3, the sum of the tetrahedra.
  // Splitting by the pyramids (facet, x_i) and (facet, x_j) gives the same sectors only when the segment
  // x_i x_j crosses the facet; elsewhere (flat cells, power centres outside their cell) it overcounts the
  // solid and zeroes R_h.
  double solid_volume = 0;
  for (int e = 0; e < nq; ++e) {
    if (rq[e] <= 0) continue;
    const Vec3 &prev = q[(e + nq - 1) % nq], &next = q[(e + 1) % nq];
    const double om = solid_angle(q[e], prev, centre_i, centre_j) + solid_angle(q[e], next, centre_i, centre_j);
    solid_volume += rq[e] * rq[e] * rq[e] * om / 3;
    g.solid[std::size_t(tag[e])] += rq[e] * rq[e] * om;
  }
  if (plate_slot >= 0) {
    // No-slip plate: its part of the region's boundary is the flat tetrahedron (b', a', x_i, x_j) on the
    // plane (both power centres lie on it), the quadrilateral of diagonals b' a' and x_i x_j.
    const Vec3 d = centre_i - centre_j, e = q[3] - q[2];
    g.solid[std::size_t(plate_slot)] += 0.5 * std::abs(d.z * e.x - d.x * e.z);
  }
  for (double s : g.solid) g.solid_total += s;
  const double fluid_volume = std::max(std::abs(dot(S, centre_i - centre_j)) / 3 - solid_volume, 0.0);
  g.hydraulic_radius = g.solid_total > 0 ? fluid_volume / g.solid_total : 0;
  return g;
}

}  // namespace densus
