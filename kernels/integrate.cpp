#include "kernels/integrate.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "kernels/grain.hpp"
#include <tbb/parallel_reduce.h>

namespace densus {

void gather_forces(std::span<const uint32_t> pair_i, const PairIndex& index, std::span<const PairForceTerm> terms,
                   const WallContacts& walls, std::span<Vec3> force, std::span<Vec3> torque) {
  parallel_for_each(force.size(), particle_grain, [&](std::size_t k) {
    Vec3 f = walls.force[0][k] + walls.force[1][k];
    Vec3 t = walls.torque[0][k] + walls.torque[1][k];
    for (uint32_t e = index.offsets[k]; e < index.offsets[k + 1]; ++e) {
      const uint32_t p = index.entries[e];
      if (pair_i[p] == k) {
        for (const auto& term : terms) {
          f += term.force[p];
          if (!term.torque_i.empty()) t += term.torque_i[p];
        }
      } else {
        for (const auto& term : terms) {
          f -= term.force[p];
          if (!term.torque_j.empty()) t += term.torque_j[p];
        }
      }
    }
    force[k] = f;
    torque[k] = t;
  });
}

namespace {
inline double sgn(double v) { return (v > 0) - (v < 0); }
inline Vec3 damped(const Vec3& f, const Vec3& v, double c) {
  return {f.x * (1 - c * sgn(f.x * v.x)), f.y * (1 - c * sgn(f.y * v.y)), f.z * (1 - c * sgn(f.z * v.z))};
}
}  // namespace

long integrate(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
               std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
               std::span<const double> mass, std::span<const double> inertia, std::span<const uint8_t> body) {
  const double dt = par.dt;
  const long n = long(pos.size());
  const long bad = tbb::parallel_reduce(
      tbb::blocked_range<long>(0, n, long(particle_grain)), n,
      [&](const tbb::blocked_range<long>& r, long first_bad) {
        for (long k = r.begin(); k < r.end(); ++k) {
          if (body[k] == uint8_t(Body::free)) {
            Vec3 f = force[k], t = torque[k];
            if (par.damping > 0) {
              f = damped(f, vel[k], par.damping);
              t = damped(t, omega[k], par.damping);
            }
            vel[k] += f * (dt / mass[k]);
            omega[k] += t * (dt / inertia[k]);
          } else {
            vel[k] = par.plate_vel[body[k] - 1];
            omega[k] = {};
          }
          pos[k] = box.wrap(pos[k] + vel[k] * dt);
          if (k < first_bad && !(finite(pos[k]) && finite(vel[k]) && finite(omega[k]))) first_bad = k;
        }
        return first_bad;
      },
      [](long a, long b) { return std::min(a, b); });
  return bad == n ? -1 : bad;
}

}  // namespace densus
