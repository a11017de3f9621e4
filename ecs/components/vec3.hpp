// Small fixed-size vector used by every component array (one contiguous buffer per field).
#pragma once
#include <cmath>

namespace densus {

struct Vec3 {
  double x = 0, y = 0, z = 0;
  constexpr Vec3() = default;
  constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
  constexpr Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3 operator-() const { return {-x, -y, -z}; }
  constexpr Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
  // One division, then three products (without -ffast-math the compiler keeps three divisions).
  constexpr Vec3 operator/(double s) const {
    const double r = 1 / s;
    return {x * r, y * r, z * r};
  }
  constexpr Vec3& operator+=(const Vec3& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3& operator-=(const Vec3& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3& operator*=(double s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  constexpr double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
  constexpr double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
  constexpr bool operator==(const Vec3& o) const = default;
};

constexpr Vec3 operator*(double s, const Vec3& v) { return v * s; }
constexpr double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
constexpr double norm2(const Vec3& a) { return dot(a, a); }
inline bool finite(const Vec3& a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// Rotate v about the unit axis u by angle theta (Rodrigues); preserves |v| exactly up to rounding.
inline Vec3 rotate(const Vec3& v, const Vec3& u, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return v * c + cross(u, v) * s + u * (dot(u, v) * (1 - c));
}

// The minimal rotation that takes unit vector a to unit vector b, applied to v. Rodrigues with
// k = a x b (|k| = sin), c = a.b (cos): v c + k x v + k (k.v) / (1 + c), exact and free of trigonometry.
// Used to carry tangential spring states with the contact frame (objectivity).
inline Vec3 rotate_a_to_b(const Vec3& v, const Vec3& a, const Vec3& b) {
  const Vec3 k = cross(a, b);
  const double c = dot(a, b);
  return v * c + cross(k, v) + k * (dot(k, v) / (1 + c));  // a = -b cannot happen within one step
}

// Rotation about the unit axis u by a small angle theta without trigonometry: the Cayley transform
// (cos, sin) = ((1 - t^2), 2t) / (1 + t^2), t = theta/2. Norm-preserving exactly; the angle is
// 2 atan(theta/2) = theta (1 - theta^2/12 + ...), an O(theta^3) error per step.
inline Vec3 rotate_small(const Vec3& v, const Vec3& u, double theta) {
  const double t = 0.5 * theta, d = 1 / (1 + t * t);
  const double c = (1 - t * t) * d, s = 2 * t * d;
  return v * c + cross(u, v) * s + u * (dot(u, v) * (1 - c));
}

}  // namespace densus
