#include "kernels/energy.hpp"
#include "ecs/components/particles.hpp"

#include "kernels/grain.hpp"

namespace densus {
namespace {

// fixed_reduce splits into the same chunks and joins them in the same order on any thread count; the grain
// (reduce_grain) is a constant of the run so that the bits do not depend on the machine either.
template <class F>
double fixed_order_sum(std::size_t n, const F& term) {
  return fixed_reduce(
      n, reduce_grain, 0.0,
      [&](std::size_t b, std::size_t e, double s) {
        for (std::size_t k = b; k < e; ++k) s += term(k);
        return s;
      },
      [](double a, double b) { return a + b; });
}

double spring_energy(double kn, double eps, double h, const Vec3& s, double ks_ratio) {
  const double d = eps - h;
  return 0.5 * kn * d * d + (ks_ratio > 0 ? dot(s, s) / (2 * ks_ratio * kn) : 0.0);
}

}  // namespace

double pair_elastic_energy(const ContactParams& par, std::span<const uint32_t> pi, std::span<const uint32_t> pj,
                           std::span<const double> radius, std::span<const double> gap, std::span<const Vec3> spring,
                           std::span<const uint8_t> contact) {
  return fixed_order_sum(pi.size(), [&](std::size_t k) {
    if (!contact[k]) return 0.0;
    const double ri = radius[pi[k]], rj = radius[pj[k]];
    return spring_energy(pair_stiffness(par.kn_over_r, ri, rj), par.roughness * 0.5 * (ri + rj), gap[k], spring[k],
                         par.ks_ratio);
  });
}

double wall_elastic_energy(const ContactParams& par, std::span<const double> radius, std::span<const uint8_t> body,
                           const WallContacts& walls) {
  return fixed_order_sum(radius.size(), [&](std::size_t k) {
    double e = 0;
    if (body[k] != uint8_t(Body::free)) return e;
    const double r = radius[k], eps = par.roughness * r;
    for (int w = 0; w < 2; ++w)
      if (walls.gap[w][k] < eps)
        e += spring_energy(par.kn_over_r * 2 * r, eps, walls.gap[w][k], walls.spring[w][k], par.ks_ratio);
    return e;
  });
}

double ordered_sum(std::span<const double> v) {
  return fixed_order_sum(v.size(), [&](std::size_t k) { return v[k]; });
}

// The restart state: the flag, the scalars and the plate vectors, in this order.
}  // namespace densus
