// Pair lubrication (docs/model.md section 3; paper eqs. 8-16), one evaluator per term, all frame invariant.
// Conventions: n from i to j, every vector on i, j gets the opposite force.
//   omega_n = n x (v_j - v_i) / (a_i + a_j + h)                   (frame rotation of the pair)
//   v_t     = n x ( l_i (w_i - omega_n) + l_j (w_j - omega_n) ),  l = a + h/2 (objective tangential velocity;
//             the torque uses the same levers, so F_s . v_t is exactly the shear power)
// Normal  (Frankel & Acrivos 1967): F_n = nu_n(h) v_n, nu_n = 3/2 pi eta a^2 / h, integrated as a Maxwell
//         element in series with the contact stiffness (eqs. 15-16): dF/dt = k_n (v_app - F / nu_n(h_film)),
//         updated exactly over a step (exponential), so it is stable for any nu_n; h_film = h + F / k_n.
// Shear   (Frankel & Acrivos): F_s = nu_s(h) v_t, nu_s = pi eta / 2 [ -2a + (2a + h) ln((2a + h)/h) ].
// Rolling (Jeffrey & Onishi 1984): C_r = -nu_r (I - n n)(w_i - w_j), nu_r = pi eta a^3 (c_r + 63/500 h/a) ln(a/h).
// Twist   (Jeffrey & Onishi): C_t = -nu_t ((w_i - w_j).n) n, nu_t = pi eta a^3 (h/a) ln(a/h). The paper prints
//         pi eta a^2 (h/a) ln(a/h), which is a force coefficient, not a torque one (dimension check); the
//         Jeffrey & Onishi term scales as pi eta a^3.
// Torques on i: (a_i + h/2) n x F_s + C_r + C_t; on j: (a_j + h/2) n x F_s - C_r - C_t.
// Regularisation [choice]: every coefficient is evaluated at h_reg = max(h, eps) (eps the roughness, where
// the contact spring takes over), so the forces stay finite for any h, overlap included, and the laws are
// exact wherever the surfaces are apart. The ln(a/h) terms are clipped at h = a (they would change sign and
// inject energy beyond it). "shift" evaluates at max(h, 0) + eps instead (the authors' code).
// Stiff viscous terms, explicit scheme (lubrication.integration = "explicit"; the default is the implicit
// solve of lubrication_implicit.hpp): the shear, rolling and twisting forces (and the normal one without
// the Maxwell element) are scaled by phi(x) = 1 / (1 + x^2/4), x = dt max(S_i, S_j). lambda_p is the largest rate of
// pair p's viscous terms in mass-weighted velocities (shear: nu_s (1/m_i + b_i^2/I_i + 1/m_j + b_j^2/I_j), rolling and
// twisting: nu (1/I_i + 1/I_j), viscous normal: nu_n (1/m_i + 1/m_j)), and S_k = sum of lambda_p over k's pairs bounds
// the largest rate of the whole viscous system on k (u'Au <= sum_k |u_k|^2 S_k). As phi decreases and max(S_i, S_j) >=
// S_k at both ends, dt lambda_max(scaled) <= max_x x phi(x) = 1 < 2 (the explicit limit) for any viscosity and gap: the
// step stays stable; the forces keep action-reaction, frame invariance and dissipativity, and are exact to O((dt S)^2)
// (1 - phi = 2 % at dt S = 0.3). The run reports the max and mean of dt S so the accuracy can be judged
// (lubrication.step_factor).
#pragma once
#include <cstdint>
#include <cmath>
#include <span>

#include "ecs/components/pairs.hpp"
#include "kernels/lubrication_params.hpp"

namespace densus {

// The four coefficients at gap h for mean radius a, regularised as above.
struct LubCoefficients {
  double nu_n = 0, nu_s = 0, nu_r = 0, nu_t = 0;
};
double regularised_gap(const LubricationParams& par, double h, double a);
// nu_n alone (no logarithm): what the Maxwell update needs at the film thickness every step.
inline double normal_coefficient(const LubricationParams& par, double h, double a) {
  return 1.5 * M_PI * par.viscosity * a * a / regularised_gap(par, h, a);
}
LubCoefficients lubrication_coefficients(const LubricationParams& par, double h, double a);

struct LubPairSpans {
  std::span<const uint32_t> i, j;
  std::span<const Vec3> branch;  // l = x_j - x_i and the gap of this step (written by the contact kernel)
  std::span<const double> gap;
  std::span<const uint8_t> edge;  // 1: the pair is lubricated (triangulation edge or inside the cut-off)
  std::span<double> fn_state;     // Maxwell normal force (>0 repulsive), carried across steps and rebuilds
  std::span<Vec3> f_normal, f_shear, torque_i, torque_j;
  std::span<double> coef;  // 4 per pair: nu_n, nu_s, nu_r, nu_t of this step
  std::span<double> rate;  // 1 per pair: lambda_p, the largest rate of its viscous terms
  // Lees-Edwards (empty otherwise): x velocity of j's image over j's (pairs.image_vx, the contact kernel's):
  // the relative velocity is v_j + image_vx x - v_i.
  std::span<const double> image_vx = {};
};
// j's velocity as pair q sees it: the image's under Lees-Edwards.
inline Vec3 image_velocity(const LubPairSpans& p, std::size_t q, const Vec3& vj) {
  return p.image_vx.empty() ? vj : Vec3{vj.x + p.image_vx[q], vj.y, vj.z};
}

// The instantaneous viscous terms of one pair at velocities (vi, wi), (vj, wj): force on i (j gets the
// opposite) and torques on i and j, each term scaled by `scale` (1, or phi in the explicit scheme).
// c = nu_n, nu_s, nu_r, nu_t; the normal term is included only when `normal` (no Maxwell element).
// Linear in the velocities: the same function is the matrix-free resistance of the implicit solve.
struct PairViscous {
  Vec3 f_normal, f_shear, torque_i, torque_j;
};
// Always inlined: it is the inner loop of every conjugate-gradient product (a call cost about a third of it).
[[gnu::always_inline]] inline PairViscous viscous_pair(const LubricationParams& par, const double* c, double scale,
                                                       bool normal, const Vec3& n, double li, double lj, const Vec3& vi,
                                                       const Vec3& wi, const Vec3& vj, const Vec3& wj) {
  PairViscous r;
  const Vec3 dv = vj - vi;
  if (normal) r.f_normal = n * (c[0] * scale * dot(dv, n));
  if (par.shear) {
    // Levers l = a + h/2 in v_t as in the torque (docs/model.md section 3): with l_i + l_j = d,
    // n x (l_i (w_i - w_n) + l_j (w_j - w_n)) = (I - n n) dv + n x (l_i w_i + l_j w_j).
    const Vec3 vt = dv - n * dot(dv, n) + cross(n, wi * li + wj * lj);
    r.f_shear = vt * (c[1] * scale);
    const Vec3 nfs = cross(n, r.f_shear);
    r.torque_i = nfs * li;
    r.torque_j = nfs * lj;
  }
  const Vec3 dw = wi - wj;
  const double dwn = dot(dw, n);
  Vec3 t;
  if (par.rolling) t += (dw - n * dwn) * (-c[2] * scale);
  if (par.twisting) t += n * (-c[3] * dwn * scale);
  r.torque_i += t;
  r.torque_j -= t;
  return r;
}

// lambda_p of one pair (see above), from its coefficients and the two spheres' inertia.
double pair_viscous_rate(const LubricationParams& par, const LubCoefficients& c, double mi, double Ii, double bi,
                         double mj, double Ij, double bj);

// Pass 1 (pairs): coefficients and the pair's damping contributions.
void lubrication_coefficients_pass(const LubricationParams& par, std::span<const double> radius,
                                   std::span<const double> mass, std::span<const double> inertia,
                                   std::span<const uint8_t> body, const LubPairSpans& p);
// Pass 2 (particles): S_k = sum of lambda_p over k's pairs, through the CSR index.
void lubrication_rates(const PairIndex& index, std::span<const double> rate, std::span<double> S);
// The Maxwell normal film over one step (eqs. 15-16), exact for frozen nu: F the force of the last step
// (> 0 repulsive), v_app the approach speed over this step, h the geometric gap.
double maxwell_normal_force(const LubricationParams& par, double F, double v_app, double h, double ra, double rb);
// Pass 3 (pairs), explicit scheme: forces and torques, the instantaneous terms scaled by phi(dt D).
void lubrication_forces(const LubricationParams& par, std::span<const Vec3> vel, std::span<const Vec3> omega,
                        std::span<const double> radius, std::span<const uint8_t> body, std::span<const double> D,
                        const LubPairSpans& p);

}  // namespace densus
