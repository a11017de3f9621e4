// Run-time guards: constructed states that must trip (with the right entity and value) and must not;
// the same answer on 1 and 2 threads.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "kernels/guards.hpp"

using namespace densus;

namespace {

constexpr double qnan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// n spheres of radius a and density rho in an affine shear profile u_x = gammadot (y - H/2) with
// velocity and spin fluctuations of relative size `fluct` (ids 1000 + k, so ids differ from indices).
struct State {
  std::vector<int64_t> id;
  std::vector<Vec3> pos, vel, omega, force, torque;
  std::vector<double> radius, mass, inertia;
  std::vector<uint8_t> body;
  State(std::size_t n, double a, double rho, double gammadot, double H, double fluct, unsigned seed = 3) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t k = 0; k < n; ++k) {
      id.push_back(1000 + int64_t(k));
      const double y = H * (0.5 + 0.5 * u(rng));
      pos.push_back({u(rng), y, u(rng)});
      const double V = gammadot * H;
      vel.push_back({gammadot * (y - 0.5 * H) + fluct * V * u(rng), fluct * V * u(rng), fluct * V * u(rng)});
      omega.push_back({fluct * gammadot * u(rng), fluct * gammadot * u(rng), -0.5 * gammadot});
      force.push_back({u(rng), u(rng), u(rng)});
      torque.push_back({u(rng), u(rng), u(rng)});
      radius.push_back(a);
      mass.push_back(4.0 / 3.0 * M_PI * a * a * a * rho);
      inertia.push_back(0.4 * mass.back() * a * a);
      body.push_back(0);
    }
  }
  ParticleStateSpans spans() const { return {id, pos, vel, omega, force, torque}; }
};

template <class F>
auto on_threads(int threads, const F& f) {
  tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
  return f();
}

}  // namespace

TEST(Guards, NonFiniteParticleReportsTheLowestIndexAndItsField) {
  State s(10000, 0.01, 2500, 1, 0.5, 0.01);  // above particle_grain: the reduction really splits
  EXPECT_FALSE(guard_finite_particles(s.spans()).tripped());
  s.vel[9000].y = qnan;
  s.torque[7000].z = -inf;
  s.force[3000].x = inf;
  for (int threads : {1, 2}) {
    const GuardReport r = on_threads(threads, [&] { return guard_finite_particles(s.spans()); });
    ASSERT_TRUE(r.tripped());
    EXPECT_EQ(r.kind, GuardKind::non_finite);
    EXPECT_EQ(r.particle, 4000);  // id of index 3000
    EXPECT_STREQ(r.field, "force");
    EXPECT_TRUE(std::isinf(r.value.x));
    EXPECT_EQ(r.message().rfind("particle 4000 has a non-finite force (inf", 0), 0u) << r.message();
  }
  s.force[3000].x = 0;
  s.torque[7000].z = 0;
  const GuardReport r = guard_finite_particles(s.spans());
  EXPECT_EQ(r.particle, 10000);
  EXPECT_STREQ(r.field, "vel");
}

TEST(Guards, NonFinitePairValueNamesThePair) {
  const std::vector<uint32_t> i = {0, 0, 1}, j = {1, 2, 2};
  const std::vector<int64_t> id = {7, 8, 9};
  std::vector<double> fn = {1.0, 2.0, 3.0};
  EXPECT_FALSE(guard_finite_pairs("lub_fn", i, j, id, fn).tripped());
  fn[2] = qnan;
  const GuardReport r = guard_finite_pairs("lub_fn", i, j, id, fn);
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.particle, 8);
  EXPECT_EQ(r.other, 9);
  EXPECT_EQ(r.message(), "pair (8, 9) has a non-finite lub_fn (nan)");
  std::vector<Vec3> spring(3);
  spring[0].y = inf;
  EXPECT_EQ(guard_finite_pairs("spring", i, j, id, spring).other, 8);
}

TEST(Guards, KineticEnergyIsExactAndTheSameOnAnyThreadCount) {
  // Two spheres: 1/2 m v^2 + 1/2 I w^2 by hand; a glued one does not count.
  const std::vector<Vec3> v = {{3, 0, 4}, {1, 1, 1}, {100, 0, 0}}, w = {{0, 0, 2}, {0, 0, 0}, {0, 0, 0}};
  const std::vector<double> m = {2, 4, 1}, I = {0.5, 1, 1};
  const std::vector<uint8_t> body = {0, 0, 1};
  EXPECT_DOUBLE_EQ(kinetic_energy(v, w, m, I, body), 0.5 * 2 * 25 + 0.5 * 0.5 * 4 + 0.5 * 4 * 3);
  State s(20000, 0.01, 2500, 10, 0.5, 0.1);
  const double e1 = on_threads(1, [&] { return kinetic_energy(s.vel, s.omega, s.mass, s.inertia, s.body); });
  const double e2 = on_threads(2, [&] { return kinetic_energy(s.vel, s.omega, s.mass, s.inertia, s.body); });
  EXPECT_EQ(std::memcmp(&e1, &e2, sizeof e1), 0) << e1 << " vs " << e2;
}

TEST(Guards, RunawayKineticEnergyTripsAndAPhysicalShearDoesNot) {
  // The dry reference: a = 0.025 m, rho = 2500, T_y = 750 Pa, I = 0.005 -> gammadot = I sqrt(T/rho) / (2a).
  const double a = 0.025, rho = 2500, T = 750, H = 0.5, kn = 5e5 * a;
  const double gammadot = 0.005 * std::sqrt(T / rho) / (2 * a);
  // Fluctuations a few times I sqrt(T/rho), a generous state for I = 0.005.
  State s(1000, a, rho, gammadot, H, 0.05);
  KineticScale k;
  for (double m : s.mass) k.free_mass += m;
  k.count = 1000;
  k.speed = gammadot * H;
  k.normal_stress = T;
  k.density = rho;
  k.mean_radius = a;
  k.kn = kn;
  const double ref = kinetic_reference(k);
  const double e = kinetic_energy(s.vel, s.omega, s.mass, s.inertia, s.body);
  EXPECT_LT(e, ref) << "a physical shear state is below the reference itself, not only below 100 x";
  EXPECT_FALSE(guard_kinetic_energy(s.id, s.vel, s.omega, s.mass, s.inertia, s.body, ref).tripped());
  // One sphere blown up by an unstable step, just past 100 E_ref, then just short of it.
  s.vel[123] = {0, 0, 0};
  s.omega[123] = {0, 0, 0};
  const double rest = kinetic_energy(s.vel, s.omega, s.mass, s.inertia, s.body);
  const double v_bound = std::sqrt(2 * (100 * ref - rest) / s.mass[123]);
  EXPECT_GT(v_bound, 100 * k.speed) << "the bound is far above the shear flow";
  s.vel[123] = {0.99 * v_bound, 0, 0};
  EXPECT_FALSE(guard_kinetic_energy(s.id, s.vel, s.omega, s.mass, s.inertia, s.body, ref).tripped());
  s.vel[123] = {1.01 * v_bound, 0, 0};
  const GuardReport r = guard_kinetic_energy(s.id, s.vel, s.omega, s.mass, s.inertia, s.body, ref);
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.kind, GuardKind::runaway_kinetic);
  EXPECT_EQ(r.particle, 1123);
  EXPECT_DOUBLE_EQ(r.bound, 100 * ref);
  EXPECT_GT(r.value.x, r.bound);
  EXPECT_NE(r.message().find("particle 1123 carries"), std::string::npos) << r.message();
  // No scale (no stress, no motion): the guard is off rather than tripping on any motion.
  EXPECT_FALSE(guard_kinetic_energy(s.id, s.vel, s.omega, s.mass, s.inertia, s.body, 0).tripped());
}

TEST(Guards, OverlapReportsTheDeepestPair) {
  const double eps = 0.035;
  const std::vector<double> radius = {0.02, 0.03, 0.025, 0.025};
  const std::vector<int64_t> id = {10, 11, 12, 13};
  const std::vector<uint32_t> i = {0, 0, 1, 2}, j = {1, 2, 3, 3};
  auto gap_for = [&](std::size_t p, double rel) {  // gap giving delta/a = rel for pair p
    const double am = 0.5 * (radius[i[p]] + radius[j[p]]);
    return (eps - rel) * am;
  };
  std::vector<double> gap = {gap_for(0, 0.05), gap_for(1, 0.0999), gap_for(2, 0.02), 0.01};
  EXPECT_FALSE(guard_overlap(i, j, gap, radius, id, eps).tripped());
  gap[2] = gap_for(2, 0.15);
  gap[1] = gap_for(1, 0.12);
  const GuardReport r = guard_overlap(i, j, gap, radius, id, eps);
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.particle, 11);
  EXPECT_EQ(r.other, 13);
  EXPECT_NEAR(r.value.x, 0.15, 1e-12);
  EXPECT_EQ(r.message().rfind("pair (11, 13) overlaps by delta/a = 0.15 > 0.1", 0), 0u) << r.message();
  // A stricter bound catches the shallower one too, but the deepest is reported.
  EXPECT_EQ(guard_overlap(i, j, gap, radius, id, eps, 0.01).other, 13);
}

TEST(Guards, PlateOverlapSkipsGluedSpheres) {
  const std::vector<double> radius = {0.02, 0.02, 0.02};
  const std::vector<int64_t> id = {1, 2, 3};
  const std::vector<uint8_t> body = {1, 0, 0};
  const double eps = 0.035;
  std::vector<double> gap = {-0.01, (eps - 0.05) * 0.02, 1.0};  // sphere 1 is glued: ignored
  EXPECT_FALSE(guard_plate_overlap(0, gap, radius, body, id, eps).tripped());
  gap[2] = (eps - 0.3) * 0.02;
  const GuardReport r = guard_plate_overlap(1, gap, radius, body, id, eps);
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.particle, 3);
  EXPECT_NEAR(r.value.x, 0.3, 1e-12);
  EXPECT_EQ(r.message().rfind("particle 3 on the top plate overlaps by delta/a = 0.3", 0), 0u) << r.message();
}

TEST(Guards, StiffnessNumber) {
  const GuardReport r = guard_stiffness_number(5e5, 1e5);  // the case: kappa = 5
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.kind, GuardKind::low_stiffness);
  EXPECT_DOUBLE_EQ(r.value.x, 5);
  EXPECT_NE(r.message().find("k_n/(a T_y) = 5 is below 100"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("at least 1e+07 Pa"), std::string::npos) << r.message();
  EXPECT_FALSE(guard_stiffness_number(5e5, 750).tripped());  // the reference scenes: kappa = 667
  EXPECT_FALSE(guard_stiffness_number(5e5, 0).tripped());
  EXPECT_FALSE(guard_stiffness_number(1e7, 1e5).tripped());  // exactly at the bound
}

namespace {
// n pairs (2k, 2k+1) of a lubricated film in nearly rolling motion: a normal dashpot F_n = -nu_n (n.dv) n and
// a shear one F_s = -nu_s u_t on the contact-point slip u = v_i - v_j + w_i x (b_i n) + w_j x (b_j n) (levers
// b = a + h/2), torques T_i = b_i n x F_s, T_j = b_j n x F_s: the exact power is -nu_n (n.dv)^2 - nu_s |u_t|^2
// <= 0, but summed term by term as a kernel does (F.v_i - F.v_j + T_i.w_i + T_j.w_j) with a slip much
// smaller than the rolling velocities its round-off has either sign. `broken` computes the slip with the
// levers a (the paper's inconsistent levers, docs/model.md section 3): that film injects energy.
struct Film {
  std::vector<uint32_t> i, j;
  std::vector<int64_t> id;
  std::vector<Vec3> vel, omega, fn, fs, ti, tj;
  std::vector<double> power;
  std::vector<uint8_t> edge;
  int positive = 0;  // pairs whose summed power is > 0
  Film(std::size_t n, bool broken) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t p = 0; p < n; ++p) {
      const double ai = 0.02 + 0.01 * u(rng), aj = 0.02 + 0.01 * u(rng), h = 0.01 * (u(rng) + 1);
      const double bi = ai + h / 2, bj = aj + h / 2;
      const Vec3 nr = {u(rng), u(rng), u(rng)}, nv = nr / norm(nr);
      const Vec3 V = {u(rng), u(rng), u(rng)}, wi = Vec3{u(rng), u(rng), u(rng)} * 50,
                 wj = Vec3{u(rng), u(rng), u(rng)} * 50;
      const double small = std::pow(10.0, -16 * (u(rng) + 1) / 2);  // slip 1e-16 .. 1 of the rolling speed
      const Vec3 roll = cross(wi, nv * bi) + cross(wj, nv * bj);
      const Vec3 vi = V, vj = V + roll + Vec3{u(rng), u(rng), u(rng)} * small;
      const Vec3 dv = vi - vj;
      const double li = broken ? ai : bi, lj = broken ? aj : bj;
      const Vec3 slip = dv + cross(wi, nv * li) + cross(wj, nv * lj);
      const Vec3 ut = slip - nv * dot(nv, slip);
      fn.push_back(nv * (-0.3 * dot(nv, dv)));
      fs.push_back(ut * -0.7);
      ti.push_back(cross(nv, fs.back()) * bi);
      tj.push_back(cross(nv, fs.back()) * bj);
      const Vec3 f = fn.back() + fs.back();
      const double P = dot(f, vi) - dot(f, vj) + dot(ti.back(), wi) + dot(tj.back(), wj);
      const uint32_t a = uint32_t(vel.size());
      vel.insert(vel.end(), {vi, vj});
      omega.insert(omega.end(), {wi, wj});
      i.push_back(a);
      j.push_back(a + 1);
      id.insert(id.end(), {a, a + 1});
      power.push_back(P);
      positive += P > 0;
      edge.push_back(1);
    }
  }
  LubPowerSpans spans() const { return {i, j, power, fn, fs, ti, tj, edge}; }
};
}  // namespace

TEST(Guards, LubricationPowerAllowsRoundOffOnly) {
  Film ok(20000, false);
  // 54 of the 20000 sums come out positive, at most 8e-17 of their power scale; the broken film below
  // reaches 3e-2.
  EXPECT_GT(ok.positive, 0) << "the construction should produce round-off of both signs";
  for (int threads : {1, 2}) {
    const GuardReport r =
        on_threads(threads, [&] { return guard_lubrication_power(ok.spans(), ok.vel, ok.omega, ok.id); });
    EXPECT_FALSE(r.tripped()) << r.message();
  }
  // Positive work beyond round-off: 1e-9 of the power scale in one pair.
  const double s = norm(ok.fn[77] + ok.fs[77]) * (norm(ok.vel[154]) + norm(ok.vel[155])) +
                   norm(ok.ti[77]) * norm(ok.omega[154]) + norm(ok.tj[77]) * norm(ok.omega[155]);
  ok.power[77] = 1e-9 * s;
  GuardReport r = guard_lubrication_power(ok.spans(), ok.vel, ok.omega, ok.id);
  ASSERT_TRUE(r.tripped());
  EXPECT_EQ(r.kind, GuardKind::lub_positive_power);
  EXPECT_EQ(r.particle, 154);
  EXPECT_EQ(r.other, 155);
  EXPECT_NEAR(r.scale, s, 1e-12 * s);
  EXPECT_NE(r.message().find("pair (154, 155) lubrication film does positive work"), std::string::npos) << r.message();
  ok.edge[77] = 0;  // not a lubricated pair: not checked
  EXPECT_FALSE(guard_lubrication_power(ok.spans(), ok.vel, ok.omega, ok.id).tripped());
  ok.power[80] = qnan;
  EXPECT_EQ(guard_lubrication_power(ok.spans(), ok.vel, ok.omega, ok.id).kind, GuardKind::non_finite);
  // Inconsistent levers inject energy in nearly rolling pairs: caught.
  Film broken(2000, true);
  EXPECT_GT(broken.positive, 0);
  r = guard_lubrication_power(broken.spans(), broken.vel, broken.omega, broken.id);
  ASSERT_TRUE(r.tripped());
  EXPECT_GT(r.value.x, 1e-9 * r.scale);
}
