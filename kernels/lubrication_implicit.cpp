#include "kernels/lubrication_implicit.hpp"
#include "ecs/components/particles.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "kernels/grain.hpp"
#include "kernels/lubrication_product.hpp"

namespace densus {
namespace {

// Symmetric 3x3 block: alpha I + sum of beta n n'.
struct Sym3 {
  double xx = 0, yy = 0, zz = 0, xy = 0, xz = 0, yz = 0;
  void add(double alpha, double beta, const Vec3& n) {
    xx += alpha + beta * n.x * n.x;
    yy += alpha + beta * n.y * n.y;
    zz += alpha + beta * n.z * n.z;
    xy += beta * n.x * n.y;
    xz += beta * n.x * n.z;
    yz += beta * n.y * n.z;
  }
  void add_terms(const double (*d)[LubSolverWork::Lanes::n], int e) {  // a pair's terms (lub_lanes_diagonal)
    xx += d[0][e];
    yy += d[1][e];
    zz += d[2][e];
    xy += d[3][e];
    xz += d[4][e];
    yz += d[5][e];
  }
  Sym3 inverse() const {  // adjugate over determinant (the blocks are positive definite: M > 0)
    Sym3 r;
    r.xx = yy * zz - yz * yz;
    r.yy = xx * zz - xz * xz;
    r.zz = xx * yy - xy * xy;
    r.xy = xz * yz - xy * zz;
    r.xz = xy * yz - xz * yy;
    r.yz = xy * xz - xx * yz;
    const double inv = 1 / (xx * r.xx + xy * r.xy + xz * r.xz);
    r.xx *= inv, r.yy *= inv, r.zz *= inv, r.xy *= inv, r.xz *= inv, r.yz *= inv;
    return r;
  }
  Vec3 operator*(const Vec3& v) const {
    return {xx * v.x + xy * v.y + xz * v.z, xy * v.x + yy * v.y + yz * v.z, xz * v.x + yz * v.y + zz * v.z};
  }
};

// Dot products over spheres summed per fixed block, then over blocks in order: the same bits on any
// thread count (the blocks depend on N only).
constexpr std::size_t dot_block = 2048;

struct Solver {
  const LubricationParams& par;
  const LubStepInput& in;
  const LubPairSpans& p;
  LubSolverWork& w;
  std::size_t n = in.vel.size();
  bool normal_inst = par.normal && !par.viscoelastic;

  bool free(std::size_t k) const { return in.body[k] == uint8_t(Body::free); }

  bool viscous(std::size_t q) const {
    const double* c = &p.coef[4 * q];
    return c[1] != 0 || c[2] != 0 || c[3] != 0 || (normal_inst && c[0] != 0);
  }

  // The pairs' normals and levers of this step, computed once for all the products, and the viscous pairs
  // packed in pair order (a fixed order: the products write per pair, so the packing changes no bits). The
  // product's pair outputs of the other pairs are zeroed here once, not in every product.
  void geometry() {
    const std::size_t m = p.i.size();
    w.pair_n.resize(m);
    w.pair_l.resize(2 * m);
    parallel_for_each(m, pair_grain_for(m), [&](std::size_t q) {
      const double ra = in.radius[p.i[q]], rb = in.radius[p.j[q]], h = p.gap[q];
      w.pair_n[q] = p.branch[q] / (h + ra + rb);
      w.pair_l[2 * q] = ra + 0.5 * h;
      w.pair_l[2 * q + 1] = rb + 0.5 * h;
      if (!viscous(q)) {
        if (!(par.normal && par.viscoelastic)) p.f_normal[q] = {};
        p.f_shear[q] = p.torque_i[q] = p.torque_j[q] = {};
      }
    });
    lub_lanes_clear(w, m);  // no allocation in the step loop once sized (tests/test_step_alloc.cpp)
    for (std::size_t q = 0; q < m; ++q) {
      if (!viscous(q)) continue;
      const double* c = &p.coef[4 * q];
      lub_lanes_push(w, uint32_t(q), p.i[q], p.j[q], w.pair_n[q], w.pair_l[2 * q], w.pair_l[2 * q + 1],
                     normal_inst ? c[0] : 0.0, c[1], c[2], c[3]);
    }
    lub_lanes_finish(w);
    lub_lanes_index(w, in.index, p.i);
  }

  // out = ms M x + rs R x on free spheres (0 on glued ones), R x gathered in the CSR order; A x with
  // ms = 1, rs = theta dt. With `velocities` (x are velocities, not increments) j's Lees-Edwards image jump
  // is added: the drag is affine in the velocities, linear in their increments. carry != 0: before a pair's
  // product is overwritten, carry times it is added to the pair's applied forces (f_shear holds the normal
  // part too until forces() splits it; see forces()). The pair law runs over the packed lanes
  // (kernels/lubrication_product.hpp).
  void apply(std::span<const Vec3> xv, std::span<const Vec3> xw, std::span<Vec3> ov, std::span<Vec3> ow, double ms,
             double rs, bool velocities = false, double carry = 0) {
    lub_lanes_product(w, xv, xw, velocities ? p.image_vx : std::span<const double>(), carry);
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
      if (!free(k)) {
        ov[k] = ow[k] = {};
        return;
      }
      Vec3 f, t;  // -R x on k (the other pairs' terms are zero: skipped)
      lub_lanes_gather(w, in.index, k, f, t);
      ov[k] = xv[k] * (ms * in.mass[k]) - f * rs;
      ow[k] = xw[k] * (ms * in.inertia[k]) - t * rs;
    });
  }

  double dot(std::span<const Vec3> av, std::span<const Vec3> aw, std::span<const Vec3> bv, std::span<const Vec3> bw) {
    const std::size_t blocks = (n + dot_block - 1) / dot_block;
    w.partial.assign(blocks, 0.0);
    parallel_for_each(blocks, 1, [&](std::size_t b) {
      double s = 0;
      for (std::size_t k = b * dot_block; k < std::min(n, (b + 1) * dot_block); ++k)
        s += densus::dot(av[k], bv[k]) + densus::dot(aw[k], bw[k]);
      w.partial[b] = s;
    });
    double s = 0;
    for (double v : w.partial) s += v;
    return s;
  }

  // Kinetic-energy norms: |a|^2 = sum m |a_v|^2 + I |a_w|^2 of a velocity change, or (inverse) sum |a_v|^2 / m +
  // |a_w|^2 / I of an impulse, the norm of the velocity change M^-1 a it makes.
  double energy_norm2(std::span<const Vec3> av, std::span<const Vec3> aw, bool inverse) {
    const std::size_t blocks = (n + dot_block - 1) / dot_block;
    w.partial.assign(blocks, 0.0);
    parallel_for_each(blocks, 1, [&](std::size_t b) {
      double s = 0;
      for (std::size_t k = b * dot_block; k < std::min(n, (b + 1) * dot_block); ++k)
        s += inverse ? norm2(av[k]) / in.mass[k] + norm2(aw[k]) / in.inertia[k]
                     : norm2(av[k]) * in.mass[k] + norm2(aw[k]) * in.inertia[k];
      w.partial[b] = s;
    });
    double s = 0;
    for (double v : w.partial) s += v;
    return s;
  }

  // Inverse diagonal blocks of A: m I + theta dt sum (nu_s P + nu_n n n) and
  // I I + theta dt sum ((nu_s l^2 + nu_r) P + nu_t n n), P = I - n n.
  void blocks() {
    lub_lanes_diagonal(w, par.theta * par.dt);
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
      double* out = &w.block_inv[12 * k];
      Sym3 bt, br;
      bt.add(in.mass[k], 0, {});
      br.add(in.inertia[k], 0, {});
      const uint32_t begin = in.index.offsets[k];
      for (uint32_t x = begin; x < begin + w.vis_count[k]; ++x) {  // the viscous pairs in the CSR order
        const LaneEntry r = lane_entry(w, w.vis_entries[x]);
        bt.add_terms(r.b.diag, r.e);
        br.add_terms(r.b.diag + (r.j ? 12 : 6), r.e);
      }
      const Sym3 it = bt.inverse(), ir = br.inverse();
      const double v[12] = {it.xx, it.yy, it.zz, it.xy, it.xz, it.yz, ir.xx, ir.yy, ir.zz, ir.xy, ir.xz, ir.yz};
      std::copy(v, v + 12, out);
    });
  }
  void precondition(std::span<const Vec3> rv, std::span<const Vec3> rw, std::span<Vec3> zv, std::span<Vec3> zw) {
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
      const double* b = &w.block_inv[12 * k];
      const Sym3 it{b[0], b[1], b[2], b[3], b[4], b[5]}, ir{b[6], b[7], b[8], b[9], b[10], b[11]};
      zv[k] = it * rv[k];
      zw[k] = ir * rw[k];
    });
  }

  void solve() {
    for (auto* v : {&w.x_v, &w.x_w, &w.r_v, &w.r_w, &w.z_v, &w.z_w, &w.p_v, &w.p_w, &w.q_v, &w.q_w, &w.b_v, &w.b_w})
      v->resize(n);
    w.block_inv.resize(12 * n);
    const double dt = par.dt;
    geometry();
    // f_other gathered from the contact, plate and Maxwell terms (into b).
    const PairForceTerm terms[2] = {in.contact, {p.f_normal, {}, {}}};  // a fixed array: no allocation per step
    gather_forces(p.i, in.index, std::span(terms, par.normal && par.viscoelastic ? 2 : 1), in.walls, w.b_v, w.b_w);
    // Warm start x0 = last step's Delta; one product gives the residual
    //   r0 = b - A x0 = dt (f_other - R (u- + theta x0)) - M x0,
    // and the norm reference is b0 = r0 + M x0 (= b when x0 = 0), the step's momentum change at x0.
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
      const bool f = free(k);
      w.x_v[k] = f ? in.force_prev[k] * (dt / in.mass[k]) : Vec3{};
      w.x_w[k] = f ? in.torque_prev[k] * (dt / in.inertia[k]) : Vec3{};
      w.z_v[k] = in.vel[k] + w.x_v[k] * par.theta;
      w.z_w[k] = in.omega[k] + w.x_w[k] * par.theta;
    });
    apply(w.z_v, w.z_w, w.q_v, w.q_w, 0, 1, true);  // R (u- + theta x0)
    lub_lanes_start_applied(w);                     // the applied forces start at f(u- + theta x0)
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
      if (!free(k)) {
        w.b_v[k] = w.b_w[k] = w.r_v[k] = w.r_w[k] = {};
        return;
      }
      w.b_v[k] = (w.b_v[k] - w.q_v[k]) * dt;
      w.b_w[k] = (w.b_w[k] - w.q_w[k]) * dt;
      w.r_v[k] = w.b_v[k] - w.x_v[k] * in.mass[k];
      w.r_w[k] = w.b_w[k] - w.x_w[k] * in.inertia[k];
    });
    blocks();
    // The stopping test: the integrator applies the forces, so the step's velocity change is x + M^-1 r, not x;
    // the solve stops when that error is at most `tolerance` of x in the kinetic-energy norm,
    // |M^-1 r|_M <= tol |x|_M. (In the preconditioner's norm, P ~ M (1 + theta dt S), a residual in the stiff
    // modes is weighted down by 1/(1 + theta dt S) while the integrator applies it in full; against b, which
    // holds dt R u-, the test loosens as the viscosity grows: both injected energy at eta = 1e4-1e6 Pa s with a
    // loose tolerance, tests/test_lubrication_implicit.cpp.)
    const double bm = energy_norm2(w.b_v, w.b_w, true);
    const double s = par.theta * dt;
    precondition(w.r_v, w.r_w, w.z_v, w.z_w);
    double rz = dot(w.r_v, w.r_w, w.z_v, w.z_w);
    double rm = energy_norm2(w.r_v, w.r_w, true), xm = energy_norm2(w.x_v, w.x_w, false);
    ++w.solves;
    w.last_iterations = 0;
    w.last_residual = 0;
    if (!(bm > 0) && !(xm > 0)) return lub_lanes_write_applied(w, p.f_shear, p.torque_i, p.torque_j);  // Delta = 0
    const double tol2 = par.tolerance * par.tolerance;
    w.p_v = w.z_v;
    w.p_w = w.z_w;
    int it = 0;
    double alpha = 0;
    while (rm > tol2 * xm) {
      if (it == par.max_iterations) {
        std::ostringstream e;
        e << "lubrication: the implicit solve did not converge in " << it << " iterations (relative residual "
          << std::sqrt(rm / xm) << ", tolerance " << par.tolerance
          << "); raise lubrication.max_iterations or lower the time step";
        throw std::runtime_error(e.str());
      }
      // the last direction's forces, theta alpha f(p), carried into the applied forces before it is replaced
      apply(w.p_v, w.p_w, w.q_v, w.q_w, 1, s, false, par.theta * alpha);
      alpha = rz / dot(w.p_v, w.p_w, w.q_v, w.q_w);
      parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
        w.x_v[k] += w.p_v[k] * alpha;
        w.x_w[k] += w.p_w[k] * alpha;
        w.r_v[k] -= w.q_v[k] * alpha;
        w.r_w[k] -= w.q_w[k] * alpha;
      });
      precondition(w.r_v, w.r_w, w.z_v, w.z_w);
      const double rz_new = dot(w.r_v, w.r_w, w.z_v, w.z_w);
      const double beta = rz_new / rz;
      rz = rz_new;
      rm = energy_norm2(w.r_v, w.r_w, true);
      xm = energy_norm2(w.x_v, w.x_w, false);
      parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {
        w.p_v[k] = w.z_v[k] + w.p_v[k] * beta;
        w.p_w[k] = w.z_w[k] + w.p_w[k] * beta;
      });
      ++it;
    }
    if (it > 0) lub_lanes_carry(w, par.theta * alpha);
    lub_lanes_write_applied(w, p.f_shear, p.torque_i, p.torque_j);
    w.last_iterations = it;
    w.last_residual = xm > 0 ? std::sqrt(rm / xm) : 0.0;
    w.iterations += it;
  }

  // The per-pair forces at u_bar = u- + theta Delta: the ones applied and summed in the stress. The drag is
  // linear, so they were summed during the solve, f(u- + theta x0) + theta sum_k alpha_k f(p_k), with no
  // further pass over the pair law (equal to the law at u_bar to round-off: tests/test_lubrication_implicit.cpp);
  // here the normal part is split off (f_shear is normal to n: v_t . n = 0) when it is in the solve.
  void forces() {
    parallel_for_each(n, particle_grain_for(n), [&](std::size_t k) {  // u_bar into z (the power diagnostics)
      w.z_v[k] = in.vel[k] + w.x_v[k] * par.theta;
      w.z_w[k] = in.omega[k] + w.x_w[k] * par.theta;
    });
    if (par.normal && par.viscoelastic) return;  // f_normal is the Maxwell film's; f_shear holds the drag alone
    const std::size_t m = p.i.size();
    parallel_for_each(m, pair_grain_for(m), [&](std::size_t q) {
      if (!viscous(q)) return;
      if (!normal_inst) {
        p.f_normal[q] = {};
        return;
      }
      const Vec3& nq = w.pair_n[q];
      const double fn = densus::dot(p.f_shear[q], nq);
      p.f_normal[q] = nq * fn;
      p.f_shear[q] -= p.f_normal[q];
      p.fn_state[q] = -fn;
    });
  }
};

}  // namespace

void lubrication_step(const LubricationParams& par, const LubStepInput& in, const LubPairSpans& p, std::span<double> D,
                      LubSolverWork& work) {
  lubrication_coefficients_pass(par, in.radius, in.mass, in.inertia, in.body, p);
  lubrication_rates(in.index, p.rate, D);
  if (!par.implicit) return lubrication_forces(par, in.vel, in.omega, in.radius, in.body, D, p);
  // The Maxwell films first (explicit in the coupling, exact over the step): they enter f_other.
  parallel_for_each(p.i.size(), pair_grain_for(p.i.size()), [&](std::size_t q) {
    const double* c = &p.coef[4 * q];
    if (c[0] == 0 && c[1] == 0 && c[2] == 0 && c[3] == 0) {
      p.fn_state[q] = 0;
      p.f_normal[q] = {};
      return;
    }
    if (!(par.normal && par.viscoelastic)) return;
    const uint32_t a = p.i[q], b = p.j[q];
    const double ra = in.radius[a], rb = in.radius[b], h = p.gap[q];
    const Vec3 n = p.branch[q] / (h + ra + rb);
    p.fn_state[q] =
        maxwell_normal_force(par, p.fn_state[q], -dot(image_velocity(p, q, in.vel[b]) - in.vel[a], n), h, ra, rb);
    p.f_normal[q] = n * (-p.fn_state[q]);
  });
  Solver s{par, in, p, work};
  s.solve();
  s.forces();
}

LubTimeStep lubrication_time_step(const LubricationParams& par, std::span<const double> radius,
                                  std::span<const double> mass, std::span<const double> inertia, double density,
                                  double radius_max, double roughness) {
  LubTimeStep r;
  if (par.implicit) return r;
  const double rmax = radius_max;
  const double mmax = 4.0 / 3.0 * M_PI * density * rmax * rmax * rmax, Imax = 0.4 * mmax * rmax * rmax;
  for (std::size_t k = 0; k < radius.size(); ++k) {
    const double am = 0.5 * (radius[k] + rmax), eps = roughness * am;
    const LubCoefficients c = lubrication_coefficients(par, par.shift ? 0.0 : par.gap_floor * eps, am);
    const double d = 1 / std::max(1e-300, pair_viscous_rate(par, c, mass[k], inertia[k], radius[k] + 0.5 * eps, mmax,
                                                            Imax, rmax + 0.5 * eps));
    if (d < r.dt) {
      r.dt = d;
      r.which = k;
    }
  }
  return r;
}

}  // namespace densus
