#include "kernels/contact.hpp"

#include <tbb/parallel_for.h>

#include "kernels/grain.hpp"

namespace densus {

void ContactEvaluator::operator()(const Vec3& l, double ri, double rj, const Vec3& vi, const Vec3& vj, const Vec3& wi,
                                  const Vec3& wj, Vec3& spring, Vec3& normal, uint8_t& contact, double& gap, Vec3& f,
                                  Vec3& ti, Vec3& tj) const {
  const double d = norm(l);
  const Vec3 n = l / d;
  const double h = d - ri - rj;
  const double eps = par.roughness * 0.5 * (ri + rj);
  gap = h;
  if (h >= eps) {
    contact = 0;
    spring = {};
    normal = n;
    f = ti = tj = {};
    return;
  }
  const double kn = pair_stiffness(par.kn_over_r, ri, rj);
  const double fn = kn * (eps - h);
  const double bi = ri + 0.5 * h, bj = rj + 0.5 * h;
  // Leapfrog: vi, vj, wi, wj are the mid-step values that moved the pair from t - dt to t, so the
  // slip and the twist of that step are taken about the mid-step normal; with it a rigid rotation
  // gives zero slip to second order in dt (first order with the end-of-step normal).
  Vec3 nm = n;
  if (contact) {
    nm = normal + n;
    nm = nm / norm(nm);
    // Carry the spring with the frame: the rotation taking the old normal to the new one, then the
    // mean spin of the pair about the normal over the step.
    spring = rotate_a_to_b(spring, normal, n);
    spring = rotate_small(spring, n, 0.5 * par.dt * dot(wi + wj, nm));
    spring -= n * dot(spring, n);
  } else {
    spring = {};
  }
  // Slip velocity of j's contact point relative to i's, in the current tangent plane.
  const Vec3 vrel = (vj - vi) - cross(wi * bi + wj * bj, nm);
  const Vec3 vt = vrel - n * dot(vrel, n);
  spring += vt * (par.ks_ratio * kn * par.dt);
  const double cap = par.tan_phi * fn;
  const double s2 = norm2(spring);
  if (s2 > cap * cap) spring *= cap / std::sqrt(s2);
  contact = 1;
  normal = n;
  f = spring - n * fn;
  const Vec3 t = cross(n, spring);
  ti = t * bi;
  tj = t * bj;
}

void contact_forces(const Box& box, const ContactParams& par, std::span<const Vec3> pos, std::span<const Vec3> vel,
                    std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                    const ContactPairSpans& p) {
  const ContactEvaluator eval{par};
  parallel_for_each(p.i.size(), pair_grain, [&](std::size_t k) {
    const uint32_t a = p.i[k], b = p.j[k];
    const Vec3 l = box.min_image(pos[b] - pos[a]);
    p.branch[k] = l;
    if (body[a] != uint8_t(Body::free) && body[a] == body[b]) {
      // Both glued to the same plate: they move rigidly together, no force acts between them.
      p.gap[k] = norm(l) - radius[a] - radius[b];
      p.contact[k] = 0;
      p.spring[k] = p.force[k] = p.torque_i[k] = p.torque_j[k] = {};
      return;
    }
    eval(l, radius[a], radius[b], vel[a], vel[b], omega[a], omega[b], p.spring[k], p.normal[k], p.contact[k], p.gap[k],
         p.force[k], p.torque_i[k], p.torque_j[k]);
  });
}

}  // namespace densus
