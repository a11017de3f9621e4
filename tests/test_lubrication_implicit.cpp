// The implicit integration of the pair drag (kernels/lubrication_implicit.hpp) against the theta-method's
// closed forms and the invariants it must keep.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "kernels/lubrication_implicit.hpp"
#include "tests/lub_cluster.hpp"

using namespace densus;
using namespace densus::testing_lub;

namespace {

LubricationParams implicit_params(double eta, double dt, double theta = 0.5) {
  LubricationParams p;
  p.viscosity = eta;
  p.implicit = true;
  p.theta = theta;
  p.tolerance = 1e-12;
  p.dt = dt;
  return p;
}

// Objective tangential velocity of pair 0 as docs/model.md section 3 writes it.
Vec3 tangential_velocity(const Cluster& c) {
  const Vec3 l = c.pos[1] - c.pos[0];
  const double d = norm(l), h = d - c.radius[0] - c.radius[1];
  const Vec3 n = l / d, dv = c.vel[1] - c.vel[0];
  const Vec3 wn = cross(n, dv) / d;
  return cross(n, (c.omega[0] - wn) * (c.radius[0] + 0.5 * h) + (c.omega[1] - wn) * (c.radius[1] + 0.5 * h));
}

double kinetic(const Cluster& c) {
  double e = 0;
  for (std::size_t k = 0; k < c.pos.size(); ++k)
    e += 0.5 * c.mass[k] * norm2(c.vel[k]) + 0.5 * c.inertia[k] * norm2(c.omega[k]);
  return e;
}

}  // namespace

TEST(LubricationImplicit, ShearModeDecaysByTheThetaMethodFactorAtAnyStiffness) {
  // Two spheres, shear term only: the slip obeys dv_t/dt = -lambda v_t with lambda the pair's rate
  // nu_s (1/m_i + l_i^2/I_i + 1/m_j + l_j^2/I_j). One step multiplies it by (1 - (1-theta) x)/(1 + theta x),
  // x = lambda dt: |factor| < 1 for any x (stable), and exp(-x) + O(x^3) at theta = 1/2.
  for (double theta : {0.5, 1.0})
    for (double x : {0.3, 5.0, 50.0}) {
      Cluster c;
      const double a = 0.02, h = 0.1 * a, u = 1e-6;
      c.add({5, 5, 5}, a);
      c.add({5 + 2 * a + h, 5, 5}, a, {0, u, 0});
      c.all_pairs();
      LubricationParams p = implicit_params(10, 1, theta);
      p.normal = p.rolling = p.twisting = false;
      const LubCoefficients k = lubrication_coefficients(p, h, a);
      const double lambda =
          pair_viscous_rate(p, k, c.mass[0], c.inertia[0], a + 0.5 * h, c.mass[1], c.inertia[1], a + 0.5 * h);
      p.dt = x / lambda;
      const double factor = (1 - (1 - theta) * x) / (1 + theta * x);
      double expected = norm(tangential_velocity(c));
      for (int s = 0; s < 4; ++s) {
        c.step(p);
        expected *= factor;
        if (std::abs(expected) < 1e-3 * u) break;  // below, the turn of n (u dt / d) is comparable
        const Vec3 vt = tangential_velocity(c);
        EXPECT_NEAR(vt.y / expected, 1.0, 1e-6) << "theta " << theta << ", x = " << x << ", step " << s;
        EXPECT_LT(std::abs(vt.x) + std::abs(vt.z), 1e-4 * u);  // n turns by u dt / d per step
      }
      EXPECT_LT(std::abs(factor), 1.0);
      if (theta == 0.5 && x < 1) {
        EXPECT_NEAR(factor, std::exp(-x), x * x * x / 12 + 1e-12);
      }
    }
}

TEST(LubricationImplicit, AppliedForcesAreTheLawAtTheThetaPoint) {
  // Six spheres, all four terms with the Maxwell film, stepped far beyond the explicit limit: the stored
  // per-pair shear forces and torques (the ones gathered and summed in the stress) equal the law at
  // u_bar = u- + theta (u+ - u-) with u+ the velocities the leapfrog produced from them.
  SplitMix64 g(21);
  Cluster c = random_cluster(g, 6, 0.05, 0.02, 0.01, 0.1, 3);
  const LubricationParams p = implicit_params(200, 2e-3);
  for (int s = 0; s < 3; ++s) c.step(p);
  double dtD = 0;
  for (double d : c.D) dtD = std::max(dtD, d * p.dt);
  EXPECT_GT(dtD, 5) << "the case must be stiff to test anything";
  const std::vector<Vec3> v0 = c.vel, w0 = c.omega, x0 = c.pos;
  c.step(p);
  const Pairs applied = c.pairs;
  // Back to the start of the step (the positions the forces used), velocities at the theta-point.
  Cluster ref = c;
  ref.pos = x0;
  for (std::size_t k = 0; k < c.pos.size(); ++k) {
    ref.vel[k] = v0[k] + (c.vel[k] - v0[k]) * p.theta;
    ref.omega[k] = w0[k] + (c.omega[k] - w0[k]) * p.theta;
  }
  LubricationParams law = viscous(p.viscosity);
  ref.forces(law);
  double worst = 0, scale = 0;
  for (std::size_t q = 0; q < c.pairs.size(); ++q) {
    worst = std::max({worst, norm(applied.f_lub_shear[q] - ref.pairs.f_lub_shear[q]),
                      norm(applied.t_lub_i[q] - ref.pairs.t_lub_i[q]) / 0.02,
                      norm(applied.t_lub_j[q] - ref.pairs.t_lub_j[q]) / 0.02});
    scale = std::max({scale, norm(ref.pairs.f_lub_shear[q]), norm(ref.pairs.t_lub_i[q]) / 0.02});
  }
  EXPECT_GT(scale, 0);
  EXPECT_LT(worst, 1e-8 * scale);
}

TEST(LubricationImplicit, MomentumKeptRigidMotionFreeAndEnergyNeverGrows) {
  // For viscosities over eight decades at a fixed dt: total momentum is unchanged (action-reaction), a
  // rigid motion feels no force, and the kinetic energy never grows (the midpoint drag dissipates
  // exactly, for any stiffness).
  SplitMix64 g(22);
  for (double eta : {1e-2, 1.0, 1e2, 1e4, 1e6}) {
    Cluster c = random_cluster(g, 8, 0.06, 0.015, 0.02, 0.1, 3);
    LubricationParams p = implicit_params(eta, 1e-3);
    p.tolerance = 1e-10;  // round-off bounds what CG can reach at condition numbers near 1e5
    p.max_iterations = 5000;
    p.viscoelastic = false;  // instantaneous normal term too: the whole drag in the solve
    auto momentum = [&] {
      Vec3 P;
      for (std::size_t k = 0; k < c.pos.size(); ++k) P += c.vel[k] * c.mass[k];
      return P;
    };
    const Vec3 P0 = momentum();
    double e = kinetic(c);
    for (int s = 0; s < 20; ++s) {
      c.step(p);
      const double e1 = kinetic(c);
      ASSERT_LE(e1, e * (1 + 1e-8)) << "eta " << eta << " step " << s;
      e = e1;
    }
    EXPECT_LT(norm(momentum() - P0), 1e-12 * norm(P0) + 1e-15) << "eta " << eta;
    // Rigid motion: U + W x x, spin W.
    const Vec3 U = random_vec(g, 0.1), W = random_vec(g, 3);
    for (std::size_t k = 0; k < c.pos.size(); ++k) {
      c.vel[k] = U + cross(W, c.pos[k]);
      c.omega[k] = W;
    }
    std::fill(c.F.begin(), c.F.end(), Vec3{});
    std::fill(c.T.begin(), c.T.end(), Vec3{});
    const LubCoefficients k = lubrication_coefficients(p, 0.035 * 0.02, 0.02);
    c.step(p);
    for (std::size_t q = 0; q < c.pairs.size(); ++q) {
      ASSERT_LT(norm(c.pairs.f_lub_shear[q]) + norm(c.pairs.f_lub_normal[q]), 1e-10 * k.nu_n * norm(U)) << eta;
      ASSERT_LT(norm(c.pairs.t_lub_i[q]), 1e-10 * k.nu_n * norm(U) * 0.02) << eta;
    }
  }
}

TEST(LubricationImplicit, DefaultToleranceStaysWithTheConvergedSolve) {
  // The scene default (tolerance 1e-2: about one iteration per step in the sweeps) against a converged solve
  // (1e-10) on the same clusters over eight decades of viscosity: momentum is kept exactly whatever the
  // residual (the applied forces are pair forces), and the kinetic energy stays within 2 tol E_0 of the
  // converged one and never rises above (1 + tol) E_0. What makes this hold at eta = 1e4-1e6 Pa s is the
  // stopping test on the velocity error the integrator applies (|M^-1 r|_M <= tol |x|_M): with the residual
  // measured in the preconditioner's norm instead, 1e-3 already gained energy there (x 1.6 at eta = 1e4 in
  // 20 steps) and blew up at 1e6, the integrator applying the residual's stiff modes in full.
  SplitMix64 g(23);
  for (double eta : {1e-2, 1.0, 1e2, 1e4, 1e6}) {
    const Cluster start = random_cluster(g, 8, 0.06, 0.015, 0.02, 0.1, 3);
    Cluster loose = start, tight = start;
    LubricationParams pl = implicit_params(eta, 1e-3);
    pl.tolerance = LubricationParams{}.tolerance;
    pl.viscoelastic = false;  // the whole drag in the solve
    LubricationParams pt = pl;
    pt.tolerance = 1e-10;
    pt.max_iterations = 5000;
    auto momentum = [](const Cluster& c) {
      Vec3 P;
      for (std::size_t k = 0; k < c.pos.size(); ++k) P += c.vel[k] * c.mass[k];
      return P;
    };
    const Vec3 P0 = momentum(start);
    const double e0 = kinetic(start), tol = pl.tolerance;
    for (int s = 0; s < 20; ++s) {
      loose.step(pl);
      tight.step(pt);
      ASSERT_LE(kinetic(loose), e0 * (1 + tol)) << "eta " << eta << " step " << s;
      ASSERT_LT(std::abs(kinetic(loose) - kinetic(tight)), 2 * tol * e0) << "eta " << eta << " step " << s;
    }
    EXPECT_LT(norm(momentum(loose) - P0), 1e-12 * norm(P0) + 1e-15) << "eta " << eta;
  }
}
