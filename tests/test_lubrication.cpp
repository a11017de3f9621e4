// Lubrication against closed forms and invariants (docs/model.md section 3).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "kernels/integrate.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/packing.hpp"
#include "tests/lub_cluster.hpp"

using namespace densus;
using namespace densus::testing_lub;

TEST(Lubrication, CoefficientsMatchTheirFormulas) {
  LubricationParams p;
  p.viscosity = 3.7;
  const double a = 0.021, eta = 3.7;
  for (double h : {0.001 * a, 0.05 * a, 0.3 * a, 0.9 * a, 2.0 * a}) {
    const LubCoefficients c = lubrication_coefficients(p, h, a);
    const double hr = std::max(h, p.roughness * a);  // "max" regularisation
    const double lg = hr < a ? std::log(a / hr) : 0.0;
    EXPECT_NEAR(c.nu_n, 1.5 * M_PI * eta * a * a / hr, 1e-13 * c.nu_n);
    const double fa = M_PI * eta / 2 * (-2 * a + (2 * a + hr) * std::log((2 * a + hr) / hr));
    EXPECT_NEAR(c.nu_s, fa, 1e-12 * fa);
    EXPECT_NEAR(c.nu_r, M_PI * eta * a * a * a * (3.0 / 20 * lg + 63.0 / 500 * hr / a * lg),
                1e-12 * M_PI * eta * a * a * a);
    EXPECT_NEAR(c.nu_t, M_PI * eta * a * a * a * (hr / a) * lg, 1e-12 * M_PI * eta * a * a * a);
    EXPECT_GT(c.nu_s, 0);
    EXPECT_GE(c.nu_r, 0);
    EXPECT_GE(c.nu_t, 0);
  }
  // Below eps and in overlap the coefficients are those at eps (finite); "shift" uses max(h,0) + eps.
  const LubCoefficients at_eps = lubrication_coefficients(p, p.roughness * a, a);
  EXPECT_EQ(lubrication_coefficients(p, -0.5 * a, a).nu_n, at_eps.nu_n);
  p.shift = true;
  EXPECT_NEAR(lubrication_coefficients(p, 0.1 * a, a).nu_n, 1.5 * M_PI * eta * a * a / (0.1 * a + p.roughness * a),
              1e-9);
  EXPECT_NEAR(lubrication_coefficients(p, -0.1 * a, a).nu_n, 1.5 * M_PI * eta * a / p.roughness, 1e-9);
  // A floor below eps: the coefficients grow down to gap_floor * eps.
  p.shift = false;
  p.gap_floor = 0.1;
  EXPECT_NEAR(lubrication_coefficients(p, 0.05 * p.roughness * a, a).nu_n, 1.5 * M_PI * eta * a / (0.1 * p.roughness),
              1e-9);
  EXPECT_NEAR(lubrication_coefficients(p, 0.5 * p.roughness * a, a).nu_n, 1.5 * M_PI * eta * a / (0.5 * p.roughness),
              1e-9);
  p.gap_floor = 1;
  // The paper's printed rolling prefactor 3/2 is a scene option.
  p.shift = false;
  p.rolling_prefactor = 1.5;
  EXPECT_NEAR(lubrication_coefficients(p, 0.1 * a, a).nu_r, M_PI * eta * a * a * a * (1.5 + 0.0126) * std::log(10.0),
              1e-12);
}

TEST(Lubrication, FrameInvariantUnderRigidMotion) {
  SplitMix64 g(3);
  for (int trial = 0; trial < 2000; ++trial) {
    Cluster c;
    const auto [ra, rb, n] = draw_pair(g);
    const double eps = 0.035 * 0.5 * (ra + rb);  // gaps from overlap to 3a
    const Vec3 xa{5, 5, 5}, xb = xa + n * (ra + rb - eps + (3 * ra + eps) * g.uniform());
    const Vec3 U = random_vec(g, 2.0), W = random_vec(g, 20.0);
    c.add(xa, ra, U + cross(W, xa), W);
    c.add(xb, rb, U + cross(W, xb), W);
    c.all_pairs();
    LubricationParams p = viscous(50);
    c.forces(p);
    const double scale = lubrication_coefficients(p, 0.01 * ra, ra).nu_n * norm(U);
    EXPECT_LT(norm(c.pairs.f_lub_normal[0]), 1e-12 * scale);
    EXPECT_LT(norm(c.pairs.f_lub_shear[0]), 1e-12 * scale);
    EXPECT_LT(norm(c.pairs.t_lub_i[0]), 1e-12 * scale * ra);
    EXPECT_LT(norm(c.pairs.t_lub_j[0]), 1e-12 * scale * ra);
  }
}

namespace {
// The viscous power of each term, written from docs/model.md section 3 independently of the kernel:
// v_t with the frame rotation omega_n and the levers a + h/2, the resistances as printed there.
struct TermPowers {
  double normal, shear, rolling, twisting;
};
TermPowers expected_powers(const LubricationParams& p, const Cluster& c) {
  const double ra = c.radius[0], rb = c.radius[1], am = 0.5 * (ra + rb);
  const Vec3 l = c.pos[1] - c.pos[0];
  const double d = norm(l), h = d - ra - rb;
  const Vec3 n = l / d, dv = c.vel[1] - c.vel[0], dw = c.omega[0] - c.omega[1];
  const Vec3 wn = cross(n, dv) / d;
  const Vec3 vt = cross(n, (c.omega[0] - wn) * (ra + 0.5 * h) + (c.omega[1] - wn) * (rb + 0.5 * h));
  const LubCoefficients k = lubrication_coefficients(p, h, am);
  const Vec3 dwt = dw - n * dot(dw, n);
  return {-k.nu_n * dot(dv, n) * dot(dv, n), -k.nu_s * norm2(vt), -k.nu_r * norm2(dwt),
          -k.nu_t * dot(dw, n) * dot(dw, n)};
}
}  // namespace

TEST(Lubrication, EachTermDissipatesExactlyForAnyPairState) {
  // Random radii, gaps from overlap (-eps) to 3a, random velocities and spins: the power of each term,
  // from the forces and torques the kernel outputs (through the production gather) and the velocities
  // it used, equals minus the term's quadratic form of docs/model.md section 3 to round-off, so it is never
  // positive. With the lever a_k in v_t and a_k + h/2 in the torque the shear identity fails (by up to
  // h/(2a) of the shear power) and pairs near h ~ a show positive power.
  SplitMix64 g(4);
  int draws = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Cluster c;
    const auto [ra, rb, n] = draw_pair(g);
    const double am = 0.5 * (ra + rb), eps = 0.035 * am;
    const double h = -eps + (3 * am + eps) * g.uniform();
    c.add({5, 5, 5}, ra, random_vec(g, 1.0), random_vec(g, 1.0 / ra));
    c.add(Vec3{5, 5, 5} + n * (ra + rb + h), rb, random_vec(g, 1.0), random_vec(g, 1.0 / rb));
    c.all_pairs();
    for (int term = 0; term < 4; ++term) {
      LubricationParams p = viscous(10);
      p.normal = term == 0;
      p.shear = term == 1;
      p.rolling = term == 2;
      p.twisting = term == 3;
      c.forces(p);
      std::vector<Vec3> F, T;
      c.totals(F, T);
      double power = 0, size = 0;
      for (int k = 0; k < 2; ++k) {
        power += dot(F[k], c.vel[k]) + dot(T[k], c.omega[k]);
        size += std::abs(dot(F[k], c.vel[k])) + std::abs(dot(T[k], c.omega[k]));
      }
      const TermPowers e = expected_powers(p, c);
      const double want = term == 0 ? e.normal : term == 1 ? e.shear : term == 2 ? e.rolling : e.twisting;
      ASSERT_LE(power, 1e-13 * size) << "term " << term << " injects energy at h/a = " << h / am;
      ASSERT_NEAR(power, want, 1e-11 * size + 1e-300)
          << "term " << term << " at h/a = " << h / am << ": power is not the term's dissipation";
      ASSERT_TRUE(finite(F[0]) && finite(T[0]) && finite(T[1]));
      ++draws;
    }
  }
  EXPECT_EQ(draws, 80000);
}

TEST(Lubrication, ActionReactionAndAngularMomentum) {
  SplitMix64 g(5);
  Cluster c = random_cluster(g, 6, 0.05, 0.02, 0.01, 1, 30);
  LubricationParams p;
  p.viscosity = 20;
  p.dt = 1e-5;
  for (int step = 0; step < 3; ++step) c.forces(p);  // Maxwell state built up
  std::vector<Vec3> F, T;
  c.totals(F, T);
  Vec3 P, L;
  double scale = 0;
  for (std::size_t k = 0; k < c.pos.size(); ++k) {
    P += F[k];
    L += cross(c.pos[k], F[k]) + T[k];
    scale += norm(F[k]) * 5 + norm(T[k]);
  }
  EXPECT_LT(norm(P), 1e-13 * scale);
  EXPECT_LT(norm(L), 1e-13 * scale);
}

namespace {
// Two equal spheres pushed together by a constant force F: returns max |h/h_Reynolds - 1| until h = h0/5.
double squeeze_error(double kn_over_r) {
  const double a = 0.025, eta = 1000, F = 1.0, h0 = 0.1 * a;
  Cluster c;
  c.add({5, 5, 5}, a);
  c.add({5 + 2 * a + h0, 5, 5}, a);
  c.all_pairs();
  LubricationParams p;
  p.viscosity = eta;
  p.normal = true;
  p.shear = p.rolling = p.twisting = false;
  p.kn_over_r = kn_over_r;
  p.roughness = 1e-3;                                         // the film never reaches eps here
  const double tau = 6 * M_PI * eta * (a / 2) * (a / 2) / F;  // Reynolds: h = h0 exp(-t / tau), R* = a/2
  p.dt = tau * 2e-6;
  double t = 0, worst = 0;
  while (true) {
    c.forces(p);
    std::vector<Vec3> Fl, Tl;
    c.totals(Fl, Tl);
    c.vel[0] += (Fl[0] + Vec3{F, 0, 0}) * (p.dt / c.mass[0]);
    c.vel[1] += (Fl[1] - Vec3{F, 0, 0}) * (p.dt / c.mass[1]);
    c.pos[0] += c.vel[0] * p.dt;
    c.pos[1] += c.vel[1] * p.dt;
    t += p.dt;
    const double h = c.pos[1].x - c.pos[0].x - 2 * a;
    if (t > 0.05 * tau) worst = std::max(worst, std::abs(h / (h0 * std::exp(-t / tau)) - 1));  // after the start-up
    if (h < 0.2 * h0) break;
  }
  return worst;
}
}  // namespace

TEST(Lubrication, SqueezeFilmApproachesReynoldsAsStiffnessGrows) {
  const double soft = squeeze_error(5e5), stiff = squeeze_error(5e7), rigid = squeeze_error(5e9);
  EXPECT_GT(soft, stiff);
  EXPECT_GT(stiff, rigid);
  EXPECT_LT(rigid, 5e-3) << "rigid limit: the Reynolds solution within 0.5 %";
}

TEST(Lubrication, MaxwellElementMatchesItsOde) {
  // Prescribed approach at constant speed: dF/dt = k (v - F / nu(h + F/k)). Reference: RK4 with a tiny step.
  const double a = 0.02, eta = 5, v = 0.01, h0 = 0.2 * a, T = 0.6 * h0 / v;
  LubricationParams p;
  p.viscosity = eta;
  p.shear = p.rolling = p.twisting = false;
  const double k = p.kn_over_r * a;  // equal spheres: k_n = kn_over_r * a
  auto rhs = [&](double t, double F) {
    const double h = h0 - v * t;
    return k * (v - F / lubrication_coefficients(p, h + F / k, a).nu_n);
  };
  double F = 0;
  const int fine = 200000;
  const double hf = T / fine;
  for (int s = 0; s < fine; ++s) {
    const double t = s * hf;
    const double k1 = rhs(t, F), k2 = rhs(t + hf / 2, F + hf / 2 * k1), k3 = rhs(t + hf / 2, F + hf / 2 * k2),
                 k4 = rhs(t + hf, F + hf * k3);
    F += hf / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  // The kernel at a DEM-sized step, the spheres moved along the prescribed gap.
  Cluster c;
  c.add({5, 5, 5}, a, {v / 2, 0, 0});
  c.add({5 + 2 * a + h0, 5, 5}, a, {-v / 2, 0, 0});
  c.all_pairs();
  const int steps = 2000;
  p.dt = T / steps;
  for (int s = 1; s <= steps; ++s) {
    // positions at the end of the step, velocities of the step (leapfrog order)
    c.pos[0].x = 5 + v / 2 * s * p.dt;
    c.pos[1].x = 5 + 2 * a + h0 - v / 2 * s * p.dt;
    c.forces(p);
  }
  EXPECT_NEAR(c.pairs.lub_fn[0] / F, 1.0, 2e-3);
  EXPECT_GT(F, 0);
}

TEST(Lubrication, PersistingPairsKeepTheirStateAcrossRebuild) {
  SplitMix64 g(9);
  Cluster c;
  for (int k = 0; k < 8; ++k) c.add(Vec3{5, 5, 5} + random_vec(g, 0.06), 0.02, random_vec(g, 1), random_vec(g, 10));
  c.all_pairs();
  LubricationParams p;
  p.viscosity = 30;
  p.dt = 1e-5;
  for (int s = 0; s < 5; ++s) c.forces(p);
  const Pairs before = c.pairs;
  // New candidate set: drop every third pair, keep the rest.
  std::vector<uint32_t> ni, nj;
  for (std::size_t q = 0; q < before.size(); ++q)
    if (q % 3) {
      ni.push_back(before.i[q]);
      nj.push_back(before.j[q]);
    }
  rebuild_pairs(c.pairs, std::move(ni), std::move(nj));
  std::fill(c.pairs.edge.begin(), c.pairs.edge.end(), 1);
  c.index.build(c.pairs.i, c.pairs.j, c.pos.size());
  // One more step from the same state, with and without the rebuild: persisting pairs agree bit for bit.
  Cluster ref = c;
  ref.pairs = before;
  ref.index.build(ref.pairs.i, ref.pairs.j, ref.pos.size());
  ref.forces(p);
  c.forces(p);
  for (std::size_t q = 0, r = 0; q < c.pairs.size(); ++q) {
    while (ref.pairs.i[r] != c.pairs.i[q] || ref.pairs.j[r] != c.pairs.j[q]) ++r;
    ASSERT_EQ(c.pairs.lub_fn[q], ref.pairs.lub_fn[r]);
    ASSERT_EQ(c.pairs.f_lub_normal[q], ref.pairs.f_lub_normal[r]);
  }
}

class StiffCase : public ::testing::TestWithParam<const char*> {};

TEST_P(StiffCase, StableAtTheDryTimeStep) {
  // eta = 1e3 Pa s, small spheres caged by large ones at gaps near eps, stepped at the dry dt, with the
  // implicit solve and with the explicit limiting factor.
  std::string rows;
  const double rs = 0.015, rl = 0.035, eps = 0.035 * 0.5 * (rs + rl);
  const Vec3 c{0.3, 0.3, 0.3};
  const Vec3 dirs[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%.17g, %.17g, %.17g, %g, 0.3, -0.2, 0.1, 5, -3, 2]", c.x, c.y, c.z, rs);
  rows += buf;
  for (const auto& d : dirs) {
    const Vec3 p = c + d * (rs + rl + 1.3 * eps);
    std::snprintf(buf, sizeof buf, ", [%.17g, %.17g, %.17g, %g]", p.x, p.y, p.z, rl);
    rows += buf;
  }
  const std::string text = "[particles]\ninline = [" + rows +
                           "]\n[box]\nlength_x = 0.6\nheight = 0.6\n[prepare]\nenabled = false\n"
                           "[shear]\nservo = false\nshear_rate = 0.0\nglue_gap = -1.0\n"
                           "[fluid]\nviscosity = 1000.0\n[lubrication]\npairs = \"cutoff\"\ncutoff = 1.0\n"
                           "integration = \"" +
                           std::string(GetParam()) + "\"\n[run]\nsteps = 1\n";
  Scene scene = load_scene_text(text, "stiff.toml");
  // The dry time step of these spheres: 0.2 of the contact limit.
  Simulation dry(load_scene_text(text, "stiff.toml"), RunOptions{});
  dry.setup_particles();
  char dt[64];
  std::snprintf(dt, sizeof dt, "time.dt=%.17g", 0.2 * dry.settings().dt_crit);
  scene.set(dt);
  Simulation sim(scene, RunOptions{});
  sim.setup_particles();
  sim.begin_shear();
  World& w = sim.world();
  auto ke = [&] {
    double e = 0;
    for (std::size_t k = 0; k < w.p.size(); ++k)
      e += 0.5 * w.p.mass[k] * norm2(w.p.vel[k]) + 0.5 * w.p.inertia[k] * norm2(w.p.omega[k]);
    return e;
  };
  const double e0 = ke();
  double emax = 0;
  for (int s = 0; s < 3000; ++s) {
    sim.step();
    emax = std::max(emax, ke());
  }
  EXPECT_LE(emax, e0) << "kinetic energy grew: the viscous update is unstable";
  // Tangential and rotational motion is damped out; the normal films act as springs here (Maxwell
  // relaxation time nu_n/k_n ~ 0.25 s against 0.9 s simulated), so part of the energy still oscillates.
  EXPECT_LT(ke(), 0.05 * e0) << "the motion should be damped";
  double dtd = 0;
  for (double d : w.lub_rate) dtd = std::max(dtd, d * w.dt);
  EXPECT_GT(dtd, 2.0) << "the case must be beyond the explicit stability limit to test anything";
}

INSTANTIATE_TEST_SUITE_P(Lubrication, StiffCase, ::testing::Values("implicit", "explicit"));
