// Soft-sphere frictional contact with roughness (docs/model.md section 2; Cundall & Strack 1979).
// A contact exists while the surface gap h < eps = roughness * a (a = mean radius of the pair);
// overlap delta = eps - h. Normal: k_n delta, k_n = kn_over_r * 2 a_i a_j / (a_i + a_j).
// Tangential: incremental spring k_s = ratio * k_n on the contact-point slip, carried with the
// contact frame by exact rotations (objective), capped by Coulomb |F_s| <= tan(phi) F_n.
// Lever arms are a_i + h/2 and a_j + h/2 (they sum to the centre distance, so a rigid rotation of
// the pair gives exactly zero slip; they differ from a_i by at most eps/2).
#pragma once
#include <cstdint>
#include <span>

#include "ecs/components/box.hpp"
#include "kernels/contact_params.hpp"
#include "ecs/components/pairs.hpp"

namespace densus {

struct ContactPairSpans {
  std::span<const uint32_t> i, j;
  std::span<Vec3> spring, branch;  // the branch is also the state the last step's normal is rebuilt from
  std::span<double> gap;
  std::span<Vec3> force, torque_i, torque_j;
  std::span<uint8_t> contact;
  std::span<double> image_vx;   // Lees-Edwards: the velocity jump of j's image (Box::image_vx), for the other pair terms
  std::span<double> slip_work;  // per pair: the Coulomb slip dissipation of this step (below)
};

inline ContactPairSpans contact_spans(Pairs& p) {
  return {p.i,           p.j,           p.spring,  p.branch,   p.gap,      p.f_contact,
          p.t_contact_i, p.t_contact_j, p.contact, p.image_vx, p.slip_work};
}

inline double pair_stiffness(double kn_over_r, double ri, double rj) { return kn_over_r * 2 * ri * rj / (ri + rj); }

// Slip dissipation of one step of the incremental spring (energy budget, kernels/energy.hpp). The spring
// carried into the current frame, s0 (|s0| = |s_old|: the frame rotation does no work), takes the trial
// s* = s0 + k_s du; Coulomb returns it to s = s* cap/|s*|. The leapfrog's energy identity pairs each force
// with the displacement of its step by the trapezoidal rule, so the work the pair took from the spheres over
// the step is (s0 + s*)/2 . du on the trial path; with du = (s* - s0)/k_s, that work minus the change of the
// stored |s|^2/(2 k_s) is exactly
//   D = (s* - s) . (s0 + s) / (2 k_s)
// (YADE's Law2_ScGeom_FrictPhys_CundallStrack counts (s* - s) . s / k_s, its one-sided form: the two differ
// by (s* - s) . du / 2, O(dt^2) a step, which summed over a run leaves an O(dt) drift in the budget).
inline double slip_dissipation(const Vec3& s0, const Vec3& trial, const Vec3& s, double ks) {
  return dot(trial - s, s0 + s) / (2 * ks);
}

// One pair: the evaluator. Updates the spring state and writes force on i and torques.
struct ContactEvaluator {
  ContactParams par;
  void operator()(const Vec3& l, double ri, double rj, const Vec3& vi, const Vec3& vj, const Vec3& wi, const Vec3& wj,
                  Vec3& spring, Vec3& normal, uint8_t& contact, double& gap, Vec3& f, Vec3& ti, Vec3& tj) const;
};

void contact_forces(const Box& box, const ContactParams& par, std::span<const Vec3> pos, std::span<const Vec3> vel,
                    std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                    const ContactPairSpans& pairs);

}  // namespace densus
