#include "kernels/integrate.hpp"
#include "ecs/components/particles.hpp"

#include <atomic>
#include <stdexcept>

#include "kernels/grain.hpp"

namespace densus {
namespace {

// The gather of NT pair terms (NT known at compile time, so the term loop unrolls and the dry step,
// one term, carries no loop over terms). The summation order is the CSR order, term by term within a
// pair: the same bits whatever the thread count.
template <int NT>
void gather_terms(std::span<const uint32_t> pair_i, const PairIndex& index, std::span<const PairForceTerm> terms,
                  const WallContacts& walls, std::span<Vec3> force, std::span<Vec3> torque) {
  const Vec3 *F[NT], *TI[NT], *TJ[NT];
  for (int t = 0; t < NT; ++t) {
    F[t] = terms[t].force.data();
    TI[t] = terms[t].torque_i.empty() ? nullptr : terms[t].torque_i.data();
    TJ[t] = terms[t].torque_j.empty() ? nullptr : terms[t].torque_j.data();
  }
  const uint32_t* off = index.offsets.data();
  const uint32_t* ent = index.entries.data();
  const uint32_t* pi = pair_i.data();
  const Vec3 *wf0 = walls.force[0].data(), *wf1 = walls.force[1].data();
  const Vec3 *wt0 = walls.torque[0].data(), *wt1 = walls.torque[1].data();
  Vec3* fo = force.data();
  Vec3* to = torque.data();
  parallel_ranges(force.size(), particle_grain_for(force.size()), [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      Vec3 f = wf0[k] + wf1[k];
      Vec3 t = wt0[k] + wt1[k];
      for (uint32_t e = off[k]; e < off[k + 1]; ++e) {
        const uint32_t p = ent[e];
        if (pi[p] == k) {
          for (int q = 0; q < NT; ++q) {
            f += F[q][p];
            if (TI[q]) t += TI[q][p];
          }
        } else {
          for (int q = 0; q < NT; ++q) {
            f -= F[q][p];
            if (TJ[q]) t += TJ[q][p];
          }
        }
      }
      fo[k] = f;
      to[k] = t;
    }
  });
}

inline double sgn(double v) { return (v > 0) - (v < 0); }
inline Vec3 damped(const Vec3& f, const Vec3& v, double c) {
  return {f.x * (1 - c * sgn(f.x * v.x)), f.y * (1 - c * sgn(f.y * v.y)), f.z * (1 - c * sgn(f.z * v.z))};
}

// Box::wrap without its two divisions and floors for the usual case of a coordinate already in
// [0, L): the same value there (p - L floor(p/L) = p), the general form otherwise.
inline double wrap_coordinate(double p, double L) { return (p >= 0 && p < L) ? p : p - L * std::floor(p / L); }

// The leapfrog over [0, n); dt_m(k), dt_I(k) give dt/m and dt/I of particle k (a division, or a
// product with a stored inverse).
template <class DtM, class DtI>
long integrate_impl(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
                    std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
                    std::span<const uint8_t> body, const DtM& dt_m, const DtI& dt_I) {
  const double dt = par.dt;
  const long n = long(pos.size());
  std::atomic<long> bad{n};  // the first non-finite particle: a min, the same whatever the chunking
  parallel_ranges(pos.size(), particle_grain_for(pos.size()), [&](std::size_t begin, std::size_t end) {
    long first_bad = n;
    for (std::size_t k = begin; k < end; ++k) {
      Vec3 v, w;
      if (body[k] == uint8_t(Body::free)) {
        Vec3 f = force[k], t = torque[k];
        if (par.damping > 0) {
          f = damped(f, vel[k], par.damping);
          t = damped(t, omega[k], par.damping);
        }
        v = vel[k] + f * dt_m(k);
        w = omega[k] + t * dt_I(k);
      } else {
        v = par.plate_vel[body[k] - 1];
        w = {};
      }
      const Vec3 x = pos[k] + v * dt;
      Vec3 xw{wrap_coordinate(x.x, box.Lx), x.y, wrap_coordinate(x.z, box.Lz)};
      if (box.sheared() && !(x.y >= 0 && x.y < box.Ly)) {  // Lees-Edwards: through a y face, remap x and v
        xw = x;
        box.wrap_sheared(xw, v);
      }
      vel[k] = v;
      omega[k] = w;
      pos[k] = xw;
      // x - x is 0 for finite x and NaN otherwise: one test for all nine components.
      const double probe = (xw.x - xw.x) + (xw.y - xw.y) + (xw.z - xw.z) + (v.x - v.x) + (v.y - v.y) + (v.z - v.z) +
                           (w.x - w.x) + (w.y - w.y) + (w.z - w.z);
      if (probe != 0 && first_bad == n) first_bad = long(k);
    }
    long cur = bad.load(std::memory_order_relaxed);
    while (first_bad < cur && !bad.compare_exchange_weak(cur, first_bad)) {
    }
  });
  return bad == n ? -1 : bad.load();
}

}  // namespace

void gather_forces(std::span<const uint32_t> pair_i, const PairIndex& index, std::span<const PairForceTerm> terms,
                   const WallContacts& walls, std::span<Vec3> force, std::span<Vec3> torque) {
  switch (terms.size()) {
    case 0: return gather_terms<0>(pair_i, index, terms, walls, force, torque);
    case 1: return gather_terms<1>(pair_i, index, terms, walls, force, torque);
    case 2: return gather_terms<2>(pair_i, index, terms, walls, force, torque);
    case 3: return gather_terms<3>(pair_i, index, terms, walls, force, torque);
    case 4: return gather_terms<4>(pair_i, index, terms, walls, force, torque);
    default: throw std::invalid_argument("gather_forces: at most 4 pair force terms");
  }
}

long integrate(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
               std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
               std::span<const double> mass, std::span<const double> inertia, std::span<const uint8_t> body) {
  const double dt = par.dt;
  return integrate_impl(
      box, par, pos, vel, omega, force, torque, body, [&](std::size_t k) { return dt / mass[k]; },
      [&](std::size_t k) { return dt / inertia[k]; });
}

long integrate_inverse(const Box& box, const IntegrateParams& par, std::span<Vec3> pos, std::span<Vec3> vel,
                       std::span<Vec3> omega, std::span<const Vec3> force, std::span<const Vec3> torque,
                       std::span<const double> inv_mass, std::span<const double> inv_inertia,
                       std::span<const uint8_t> body) {
  const double dt = par.dt;
  return integrate_impl(
      box, par, pos, vel, omega, force, torque, body, [&](std::size_t k) { return dt * inv_mass[k]; },
      [&](std::size_t k) { return dt * inv_inertia[k]; });
}

}  // namespace densus
