#include "kernels/lubrication.hpp"
#include "ecs/components/particles.hpp"

#include <algorithm>
#include <cmath>
#include <tbb/parallel_for.h>

#include "kernels/grain.hpp"

namespace densus {

double regularised_gap(const LubricationParams& par, double h, double a) {
  const double eps = par.roughness * a;
  return par.shift ? std::max(h, 0.0) + eps : std::max(h, par.gap_floor * eps);
}

LubCoefficients lubrication_coefficients(const LubricationParams& par, double h, double a) {
  const double eta = par.viscosity;
  const double hr = regularised_gap(par, h, a);
  const double lg = std::max(std::log(a / hr), 0.0);  // clipped at h = a
  LubCoefficients c;
  if (par.normal) c.nu_n = normal_coefficient(par, h, a);
  if (par.shear) c.nu_s = 0.5 * M_PI * eta * (-2 * a + (2 * a + hr) * std::log((2 * a + hr) / hr));
  if (par.rolling) c.nu_r = M_PI * eta * a * a * a * (par.rolling_prefactor + 0.126 * hr / a) * lg;
  if (par.twisting) c.nu_t = M_PI * eta * a * a * a * (hr / a) * lg;
  return c;
}

namespace {
bool active(const LubricationParams& par, const LubPairSpans& p, std::size_t k, std::span<const uint8_t> body,
            uint32_t a, uint32_t b) {
  if (!p.edge[k]) return false;
  return !(body[a] != uint8_t(Body::free) && body[a] == body[b]);  // same rigid plate layer
}
}  // namespace

double pair_viscous_rate(const LubricationParams& par, const LubCoefficients& c, double mi, double Ii, double bi,
                         double mj, double Ij, double bj) {
  return c.nu_s * (1 / mi + bi * bi / Ii + 1 / mj + bj * bj / Ij) + (c.nu_r + c.nu_t) * (1 / Ii + 1 / Ij) +
         (par.viscoelastic ? 0.0 : c.nu_n * (1 / mi + 1 / mj));
}

void lubrication_coefficients_pass(const LubricationParams& par, std::span<const double> radius,
                                   std::span<const double> mass, std::span<const double> inertia,
                                   std::span<const uint8_t> body, const LubPairSpans& p) {
  parallel_for_each(p.i.size(), pair_grain_for(p.i.size()), [&](std::size_t k) {
    const uint32_t a = p.i[k], b = p.j[k];
    double* c = &p.coef[4 * k];
    double& r = p.rate[k];
    const double ra = radius[a], rb = radius[b], am = 0.5 * (ra + rb);
    const double h = p.gap[k];
    const bool on = active(par, p, k, body, a, b) && (par.cutoff < 0 || h < par.cutoff * am);
    if (!on) {
      c[0] = c[1] = c[2] = c[3] = 0;
      r = 0;
      return;
    }
    const LubCoefficients lc = lubrication_coefficients(par, h, am);
    c[0] = lc.nu_n;
    c[1] = lc.nu_s;
    c[2] = lc.nu_r;
    c[3] = lc.nu_t;
    r = pair_viscous_rate(par, lc, mass[a], inertia[a], ra + 0.5 * h, mass[b], inertia[b], rb + 0.5 * h);
  });
}

void lubrication_rates(const PairIndex& index, std::span<const double> rate, std::span<double> S) {
  parallel_for_each(S.size(), particle_grain_for(S.size()), [&](std::size_t k) {
    double s = 0;
    for (uint32_t e = index.offsets[k]; e < index.offsets[k + 1]; ++e) s += rate[index.entries[e]];
    S[k] = s;
  });
}

double maxwell_normal_force(const LubricationParams& par, double F, double v_app, double h, double ra, double rb) {
  const double kn = par.kn_over_r * 2 * ra * rb / (ra + rb);
  // Film thickness = geometric gap plus the elastic deflection F/k_n of the previous step.
  const double nu = normal_coefficient(par, h + F / kn, 0.5 * (ra + rb));
  const double F_inf = nu * v_app;
  return F_inf + (F - F_inf) * std::exp(-kn * par.dt / nu);
}

void lubrication_forces(const LubricationParams& par, std::span<const Vec3> vel, std::span<const Vec3> omega,
                        std::span<const double> radius, std::span<const uint8_t> body, std::span<const double> D,
                        const LubPairSpans& p) {
  parallel_for_each(p.i.size(), pair_grain_for(p.i.size()), [&](std::size_t k) {
    const uint32_t a = p.i[k], b = p.j[k];
    const double* c = &p.coef[4 * k];
    if (c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0) {
      p.fn_state[k] = 0;
      p.f_normal[k] = p.f_shear[k] = p.torque_i[k] = p.torque_j[k] = {};
      return;
    }
    const double ra = radius[a], rb = radius[b];
    const double h = p.gap[k];
    const Vec3 n = p.branch[k] / (h + ra + rb);
    const Vec3 vb = image_velocity(p, k, vel[b]);
    const Vec3 dv = vb - vel[a];
    const double x = par.dt * std::max(D[a], D[b]);
    const double implicit = 1.0 / (1.0 + 0.25 * x * x);

    // Normal: approach speed v_app > 0 when closing; the force on i is -F n (repulsive while closing).
    if (par.normal && par.viscoelastic) {
      p.fn_state[k] = maxwell_normal_force(par, p.fn_state[k], -dot(dv, n), h, ra, rb);
      p.f_normal[k] = n * (-p.fn_state[k]);
    }
    const PairViscous v = viscous_pair(par, c, implicit, par.normal && !par.viscoelastic, n, ra + 0.5 * h, rb + 0.5 * h,
                                       vel[a], omega[a], vb, omega[b]);
    if (par.normal && !par.viscoelastic) {
      p.fn_state[k] = -dot(v.f_normal, n);
      p.f_normal[k] = v.f_normal;
    } else if (!par.normal) {
      p.f_normal[k] = {};
    }
    p.f_shear[k] = v.f_shear;
    p.torque_i[k] = v.torque_i;
    p.torque_j[k] = v.torque_j;
  });
}

}  // namespace densus
