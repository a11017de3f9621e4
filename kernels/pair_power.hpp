// Power of the lubrication forces and torques on each pair (reliability diagnostics of the film):
//   P = F . (v_i - v_j) + T_i . w_i + T_j . w_j,  F = f_lub_normal + f_lub_shear on i (j gets -F),
// T_i, T_j the lubrication torques on i and j, with the velocities the forces were computed from.
// A purely viscous film dissipates, P <= 0 (the shear, rolling and twisting terms are -nu |.|^2 forms of
// the objective relative velocities, kernels/lubrication.hpp); the Maxwell normal element may give back
// the elastic energy it stored, so its full power F_n . (v_i - v_j) may be positive on a rebounding pair.
// With `maxwell_coef` (lub_coef, 4 per pair, nu_n first) the normal term is its dashpot part only,
// -|F_n|^2 / nu_n (the series spring stores and returns energy; docs/model.md section 3): then P <= 0 always.
#pragma once
#include <cstdint>
#include <span>

#include "kernels/grain.hpp"
#include "ecs/components/vec3.hpp"

namespace densus {

inline void lubrication_power(std::span<const uint32_t> pi, std::span<const uint32_t> pj, std::span<const Vec3> vel,
                              std::span<const Vec3> omega, std::span<const Vec3> f_normal,
                              std::span<const Vec3> f_shear, std::span<const Vec3> torque_i,
                              std::span<const Vec3> torque_j, std::span<double> power,
                              std::span<const double> maxwell_coef = {}, std::span<const double> image_vx = {}) {
  parallel_for_each(pi.size(), pair_grain, [&](std::size_t k) {
    const uint32_t a = pi[k], b = pj[k];
    Vec3 dv = vel[a] - vel[b];
    if (!image_vx.empty()) dv.x -= image_vx[k];  // Lees-Edwards: j's image velocity
    const double nu_n = maxwell_coef.empty() ? 0 : maxwell_coef[4 * k];
    const double normal = nu_n > 0 ? -dot(f_normal[k], f_normal[k]) / nu_n : dot(f_normal[k], dv);
    power[k] = normal + dot(f_shear[k], dv) + dot(torque_i[k], omega[a]) + dot(torque_j[k], omega[b]);
  });
}

}  // namespace densus
