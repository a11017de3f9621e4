// Run-time guards (docs/model.md section 12): pure checks over component spans. Each returns the offending entity
// (the lowest index, or the largest value with ties to the lowest index, so the answer is the same on any
// thread count) with its values; the caller adds the step and time and turns a tripped guard into an error.
// Ids in reports are particle ids (Particles::id), not array indices.
#pragma once
#include <cstdint>
#include <span>
#include <string>

#include "ecs/components/vec3.hpp"

namespace densus {

enum class GuardKind : uint8_t {
  ok = 0,
  non_finite,          // a particle or pair value is NaN or infinite
  runaway_kinetic,     // kinetic energy above a multiple of its reference scale
  overlap,             // contact spring compression delta/a above the bound
  lub_positive_power,  // a lubricated pair doing positive work beyond round-off
  low_stiffness,       // set-up warning: stiffness number k_n/(a T_y) below the bound
  film_compression,    // set-up warning: the closest lubrication film compresses its spring beyond the bound
};
const char* guard_name(GuardKind k);

struct GuardReport {
  GuardKind kind = GuardKind::ok;
  int64_t particle = -1;   // particle id, or the pair's first particle id
  int64_t other = -1;      // the pair's second particle id (-1: not a pair; -2: the bottom, -3: the top plate)
  const char* field = "";  // which value ("vel", "lub_fn", "kinetic energy", ...)
  Vec3 value;              // the offending value (scalars in value.x)
  bool vector = false;     // value is a vector (print all three components)
  double bound = 0;        // the limit it broke
  double scale = 0;        // the reference it is measured against (kinetic energy, power scale)
  bool tripped() const { return kind != GuardKind::ok; }
  // Step-free sentence, e.g. "pair (12, 40) overlaps by delta/a = 0.14 > 0.1"; "" when not tripped.
  std::string message() const;
};

// ---- non-finite state -------------------------------------------------------------------------------
struct ParticleStateSpans {
  std::span<const int64_t> id;
  std::span<const Vec3> pos, vel, omega, force, torque;  // empty spans are skipped
};
GuardReport guard_finite_particles(const ParticleStateSpans& s);
// A per-pair component (e.g. "lub_fn", "spring"): pairs (i, j) are particle indices.
GuardReport guard_finite_pairs(const char* field, std::span<const uint32_t> i, std::span<const uint32_t> j,
                               std::span<const int64_t> id, std::span<const double> values);
GuardReport guard_finite_pairs(const char* field, std::span<const uint32_t> i, std::span<const uint32_t> j,
                               std::span<const int64_t> id, std::span<const Vec3> values);

// ---- runaway kinetic energy -------------------------------------------------------------------------
// Reference scale E_ref = 1/2 M (V^2 + T_y / rho) + E_el (M the mass of the free spheres):
//  - 1/2 M V^2: the mean flow when every sphere moves at the largest plate speed V (shear or confinement);
//    the affine profile has at most this;
//  - 1/2 M T_y / rho: what the confining stress gives each sphere when it pushes it over its own size
//    (a sphere of mass m ~ rho d^3 under a force T_y d^2 over a distance d: m v^2 ~ T_y d^3); at inertial
//    number I the velocity fluctuations are ~ I sqrt(T_y / rho), far below this;
//  - E_el = N z/2 f^2 / (2 k_n), f = T_y (2a)^2, z = 6: all elastic energy the contacts store at T_y
//    (released at once, it cannot give more kinetic energy than this).
// A physical run stays below E_ref (energy is only injected by the plates at rate T_y S V, and the
// packing dissipates it); the guard trips at `factor` times E_ref (default 100): an explicit-integration
// instability grows exponentially, so it passes a factor of 100 within a few steps of becoming visible.
struct KineticScale {
  double free_mass = 0;      // M, kg
  double count = 0;          // N free spheres
  double speed = 0;          // V: largest plate speed (shear V = gammadot H, or the confinement cap), m/s
  double normal_stress = 0;  // T_y, Pa
  double density = 0;        // rho, kg/m^3
  double mean_radius = 0;    // a, m
  double kn = 0;             // typical pair stiffness k_n (kn_over_r * a), N/m
};
double kinetic_reference(const KineticScale& s);
// 1/2 sum m v^2 + 1/2 sum I w^2 over free spheres (body == 0); a fixed-order sum (deterministic).
double kinetic_energy(std::span<const Vec3> vel, std::span<const Vec3> omega, std::span<const double> mass,
                      std::span<const double> inertia, std::span<const uint8_t> body);
// Trips when E > factor * E_ref; reports E, the bound and the free particle with the largest kinetic energy.
// E_ref <= 0 disables the guard (no scale to judge against).
GuardReport guard_kinetic_energy(std::span<const int64_t> id, std::span<const Vec3> vel, std::span<const Vec3> omega,
                                 std::span<const double> mass, std::span<const double> inertia,
                                 std::span<const uint8_t> body, double reference, double factor = 100);

// ---- overlaps ---------------------------------------------------------------------------------------
// Contact spring compression delta = eps - h (docs/model.md section 2), eps = roughness * a, over a: the mean pair
// radius for sphere pairs, a_k for a sphere on a plate. Reports the largest delta/a if above `bound`.
GuardReport guard_overlap(std::span<const uint32_t> i, std::span<const uint32_t> j, std::span<const double> gap,
                          std::span<const double> radius, std::span<const int64_t> id, double roughness,
                          double bound = 0.1);
// Sphere-plate gaps (WallContacts::gap[w]) of free spheres; `plate` 0 bottom, 1 top.
GuardReport guard_plate_overlap(int plate, std::span<const double> gap, std::span<const double> radius,
                                std::span<const uint8_t> body, std::span<const int64_t> id, double roughness,
                                double bound = 0.1);
// Set-up: the stiffness number kappa = k_n / (a T_y) = stiffness_over_radius / T_y. Under T_y a contact carries
// f ~ T_y (2a)^2 and compresses delta = f / k_n, so delta/a ~ 4/kappa (20 % measured at kappa = 5): below
// kappa = 100 overlaps exceed a few % of a radius and the rigid-grain rheology is not what is simulated.
// Returns low_stiffness (a warning) below `bound`; T_y = 0 never warns.
GuardReport guard_stiffness_number(double stiffness_over_radius, double normal_stress, double bound = 100);

// Set-up: the stress scale of the lubrication films. The stiffness number above sees only T_y, but at a
// high viscosity or rate the films load the springs far more (through the Maxwell element the film force
// compresses the same k_n as the contact, docs/model.md section 3). The film force a pair ends up carrying is what the
// flow drives into it, a multiple of the viscous stress eta gammadot times (2a)^2, so
//   delta/a ~ C eta gammadot / (k_n/a),   C = 270,
// C measured on the stability map (bench/RESULTS.md, Reliability IV; N = 200, I = 0.14): the largest overlaps
// were 0.08-0.12 a at eta gammadot = 157 Pa (shear_lub.toml, any eps/a from 0.001 to 0.1) and the 0.25 guard
// tripped at 460 and 630 Pa (300 Pa s; T_y = 3e3 Pa at Iv = 0.21), C = 270-320. It is the normal film at the
// smallest regularised gap h = eps a under the affine approach 2 a gammadot, 3 pi / eps, at the reference
// eps/a = 0.035, but the map shows no dependence on eps (the films arrest the approach before h = eps a), so
// the roughness is not in it. Like 4/kappa it is an estimate of the largest compression, not a bound.
// Returns film_compression with value = {delta/a, eta gammadot, k_n/a needed for delta/a = bound} when
// delta/a > bound.
inline constexpr double kFilmLoad = 270;
// The set-up warns above this estimate: 0.085 for shear_lub.toml (quiet), 0.24 at 300 Pa s (warned).
inline constexpr double kFilmWarn = 0.15;
GuardReport guard_film_compression(double viscous_stress, double stiffness_over_radius, double bound);

// ---- lubrication power ------------------------------------------------------------------------------
// lub_power[p]: the power of pair p's viscous film terms (W), <= 0 for a dissipative film: for the
// visco-elastic normal term only its dashpot part -F_n^2 / nu_n (the series spring stores and returns
// energy). The round-off of such a sum is bounded by the unit round-off times the sum of the magnitudes of
// its products, bounded here by the pair's power scale
//   s_p = |F_n + F_s| (|v_i| + |v_j|) + |T_i| |w_i| + |T_j| |w_j|   (lubrication force and torques of the pair).
// Trips when lub_power[p] > rel_tol * s_p for the pair with the largest lub_power / s_p; rel_tol = 1e-12 is
// ~ 5000 ulps: far above the round-off of a few dozen products and far below a real lever or sign error
// (a relative error h / 2a in the levers gives positive powers ~ 1e-2 of the dissipation).
struct LubPowerSpans {
  std::span<const uint32_t> i, j;
  std::span<const double> power;             // lub_power
  std::span<const Vec3> f_normal, f_shear;   // lubrication force on i
  std::span<const Vec3> torque_i, torque_j;  // lubrication torques
  std::span<const uint8_t> edge;             // 1: lubricated (empty: every pair)
};
GuardReport guard_lubrication_power(const LubPowerSpans& p, std::span<const Vec3> vel, std::span<const Vec3> omega,
                                    std::span<const int64_t> id, double rel_tol = 1e-12);

}  // namespace densus
