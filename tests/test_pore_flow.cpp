// The pressure solve and the fluid forces of PoreFlow: invariants of the mass balance, rigid motions,
// the momentum balance in a pressure gradient, and permeabilities against Kozeny-Carman and Zick & Homsy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <tbb/task_arena.h>

#include "flow/pore_flow.hpp"
#include "flow_packing.hpp"

using namespace densus;
using densus::testing::Packing;
using densus::testing::random_velocities;

namespace {
const Vec3 kRest[2] = {};

PoreFlow flow(const Packing& p, const FlowParams& fp) {
  PoreFlow f;
  f.rebuild(p.box, p.pos, p.radius, p.y_bottom, p.y_top, fp);
  EXPECT_TRUE(f.report().solver.ok);
  return f;
}

// Permeability under a pressure drop dp from the bottom to the top plate, particles at rest: k = eta Q H / (A dp).
// floor: the conductance floor (FlowParams::clamp_lo, x median); balance: tolerance of Q_in + Q_out = 0.
double permeability(const Packing& p, double eta, double floor = 1e-4, double balance = 1e-10) {
  FlowParams fp;
  fp.viscosity = eta;
  fp.clamp_lo = floor;
  fp.bc[0] = {true, 1.0};
  fp.bc[1] = {true, 0.0};
  PoreFlow f = flow(p, fp);
  const std::vector<Vec3> v(p.pos.size());
  f.solve(p.pos, v, p.y_bottom, p.y_top, kRest);
  const double q_top = f.plate_flux(1), q_bottom = f.plate_flux(0);
  EXPECT_NEAR(q_top + q_bottom, 0, balance * std::abs(q_top)) << "what enters at the bottom leaves at the top";
  return eta * q_top * (p.y_top - p.y_bottom) / (p.box.Lx * p.box.Lz * 1.0);
}
}  // namespace

TEST(PoreFlow, AtRestNoPressure) {
  const Packing p = densus::testing::random_packing(300, 0.58, 1);
  PoreFlow f = flow(p, FlowParams{});
  const std::vector<Vec3> v(p.pos.size());
  f.solve(p.pos, v, p.y_bottom, p.y_top, kRest);
  for (double x : f.pressure()) ASSERT_EQ(x, 0.0);
}

// Random velocities: every pore's outflow balances its volume rate, and the total rate of the pores with an
// unknown pressure leaves through the top plate (p = 0), to round-off.
TEST(PoreFlow, ThroatFluxesBalanceVolumeRates) {
  const Packing p = densus::testing::random_packing(400, 0.6, 2);
  PoreFlow f = flow(p, FlowParams{});
  const auto v = random_velocities(p.pos.size(), 3);
  const Vec3 plates[2] = {{0, 0.5, 0}, {1, -0.3, 0}};
  f.solve(p.pos, v, p.y_bottom, p.y_top, plates);
  const auto& net = f.network();
  const auto q = f.throat_flux();
  std::vector<double> out(net.size(), 0);
  for (std::size_t t = 0; t < q.size(); ++t) {
    out[std::size_t(net.throat_a[t])] += q[t];
    out[std::size_t(net.throat_b[t])] -= q[t];
  }
  double total = 0, scale = 0, worst = 0;
  for (std::size_t r = 0; r < net.size(); ++r) {
    scale += std::abs(f.volume_rate()[r]);
    if (net.dirichlet[r] >= 0) continue;
    total += f.volume_rate()[r];
    worst = std::max(worst, std::abs(out[r] + f.volume_rate()[r]));
  }
  EXPECT_LT(worst, 1e-9 * scale / double(net.size()));
  EXPECT_NEAR(total + f.plate_flux(1), 0, 1e-10 * scale);
  // The run loop's check (observables flow_balance_*, summary flow_balance_max) says the same.
  EXPECT_LT(f.balance().pore, 1e-9);
  EXPECT_LT(f.balance().total, 1e-10);
  EXPECT_GT(f.balance().pore, 0.0);  // computed, not a constant: round-off is never exactly zero here
}

// A rigid translation along x and z changes no pore volume: no pressure (relative to the pressure of a
// random motion of the same speed).
TEST(PoreFlow, RigidTranslationNoPressure) {
  const Packing p = densus::testing::random_packing(300, 0.6, 4);
  PoreFlow f = flow(p, FlowParams{});
  const std::vector<Vec3> v(p.pos.size(), Vec3{1.3, 0, -0.7});
  const Vec3 plates[2] = {{1.3, 0, -0.7}, {1.3, 0, -0.7}};
  f.solve(p.pos, v, p.y_bottom, p.y_top, plates);
  double pt = 0;
  for (double x : f.pressure()) pt = std::max(pt, std::abs(x));
  f.solve(p.pos, random_velocities(p.pos.size(), 5), p.y_bottom, p.y_top, kRest);
  double pr = 0;
  for (double x : f.pressure()) pr = std::max(pr, std::abs(x));
  EXPECT_LT(pt, 1e-11 * pr);
}

// Periodic gradient G along x, no-flux plates, particles at rest: the fluid's momentum balance puts
// -G V_box on the particles and plates (pressure part and throat drag together). The PFV split of the
// force among the facet spheres (cuts and solid shares, not facet centroids) makes it approximate: 5 %.
// The pressure part alone, the buoyancy-like force, comes out above -G V_solid (measured 1.34): p is one
// value per pore, taken at the power centre, which lies about 1.3 radii from the sphere centres, while the
// surface it acts on is at one radius; the test brackets it in [1, 1.6].
TEST(PoreFlow, ForceInUniformGradient) {
  const Packing p = densus::testing::random_packing(500, 0.6, 6);
  for (bool drag : {true, false}) {
    FlowParams fp;
    fp.bc[1] = {false, 0};
    fp.gradient = {-2.0, 0, 0};
    fp.viscous_drag = drag;
    PoreFlow f = flow(p, fp);
    EXPECT_EQ(f.report().pinned_pore, 0);
    const std::vector<Vec3> v(p.pos.size());
    f.solve(p.pos, v, p.y_bottom, p.y_top, kRest);
    std::vector<Vec3> F(p.pos.size());
    Vec3 plate[2];
    f.forces(F, plate);
    Vec3 total = plate[0] + plate[1];
    for (const Vec3& x : F) total += x;
    const double expect = -fp.gradient.x * (drag ? p.volume() : p.solid_volume());
    std::printf("gradient force (%s): %.6g expected %.6g ratio %.4f, on plates %.4g, transverse %.3g\n",
                drag ? "total" : "pressure", total.x, expect, total.x / expect, (plate[0] + plate[1]).x,
                std::hypot(total.y, total.z) / expect);
    if (drag)
      EXPECT_NEAR(total.x / expect, 1.0, 0.05);
    else
      EXPECT_TRUE(total.x / expect > 1.0 && total.x / expect < 1.6) << total.x / expect;
    EXPECT_LT(std::hypot(total.y, total.z), 0.05 * std::abs(expect));
  }
}

// Forces are the same bits on 1 and 3 threads (per-particle gather in a fixed order; grain 512, so
// N = 2500 splits into 5 chunks).
TEST(PoreFlow, ForcesDeterministic) {
  const Packing p = densus::testing::random_packing(2500, 0.6, 7, 0.2, 200, 2e-2);
  PoreFlow f = flow(p, FlowParams{});
  f.solve(p.pos, random_velocities(p.pos.size(), 8), p.y_bottom, p.y_top, kRest);
  std::vector<Vec3> a(p.pos.size()), b(p.pos.size());
  Vec3 pa[2], pb[2];
  tbb::task_arena(1).execute([&] { f.forces(a, pa); });
  tbb::task_arena(3).execute([&] { f.forces(b, pb); });
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]);
  ASSERT_EQ(pa[0], pb[0]);
  ASSERT_EQ(pa[1], pb[1]);
}

// Kozeny-Carman k = d^2 n^3 / (180 (1 - n)^2) (Sauter diameter) across porosities, alpha = 1.
// Also the conductance floor's effect (the run loop's default 1e-2 of the median, YADE's 1e-4, none): the
// floored throats are nearly closed (touching triplets), so the floor hardly changes k (measured < 2 %).
// Without a floor, throats of zero conductance leave the matrix nearly singular: the balance holds to 1e-6.
TEST(PoreFlow, PermeabilityKozenyCarman) {
  for (double phi : {0.45, 0.52, 0.58, 0.62}) {
    const Packing p = densus::testing::random_packing(800, phi, 11);
    const double k = permeability(p, 1.0);
    double d3 = 0, d2 = 0;
    for (double r : p.radius) d3 += std::pow(2 * r, 3), d2 += std::pow(2 * r, 2);
    const double d = d3 / d2, n = 1 - p.solid_volume() / p.volume();
    const double kc = d * d * n * n * n / (180 * (1 - n) * (1 - n));
    const double k2 = permeability(p, 1.0, 1e-2), k0 = permeability(p, 1.0, 0.0, 1e-6);
    std::printf("KC: phi %.3f porosity %.3f k %.5g k_KC %.5g ratio %.3f (floor 1e-2: %.3f, 0: %.3f)\n", phi, n, k, kc,
                k / kc, k2 / kc, k0 / kc);
    EXPECT_GT(k / kc, 0.8);  // measured 1.02 (phi 0.62) to 1.46 (phi 0.45) (bench/results/pore_flow.md)
    EXPECT_LT(k / kc, 2);
    EXPECT_NEAR(k2 / k, 1, 0.05);
    EXPECT_GE(k2, k);  // a higher floor only opens throats
    EXPECT_NEAR(k0 / k, 1, 0.01);
  }
}

// Zick & Homsy (1982) simple cubic arrays: k = 2 a^2 / (9 phi K), K from their table (docs/pore_flow.md section 7).
// The pore network overestimates the Stokes permeability of loose arrays and approaches it as they densify:
// measured 4.6 at phi 0.125 down to 1.36 at 0.45, as YADE's FlowEngine gives on the same lattices
// (bench/results/pore_flow.md).
TEST(PoreFlow, PermeabilityZickHomsy) {
  const double phis[] = {0.125, 0.216, 0.343, 0.45}, Ks[] = {4.292, 7.442, 15.4, 28.1};
  double last = 1e300;
  for (int c = 0; c < 4; ++c) {
    const double a = 1, l = a * std::cbrt(4 * M_PI / (3 * phis[c]));
    const Packing p = densus::testing::cubic_lattice(4, a, l, 1e-3, 3);
    const double k = permeability(p, 1.0), kzh = 2 * a * a / (9 * phis[c] * Ks[c]);
    std::printf("ZH: phi %.3f k %.5g k_ZH %.5g ratio %.3f\n", phis[c], k, kzh, k / kzh);
    EXPECT_GT(k / kzh, 1.0);
    EXPECT_LT(k / kzh, 6);
    EXPECT_LT(k / kzh, last);  // closer to Stokes at every denser array
    last = k / kzh;
  }
}

// The permeability of lattices does not depend on the jitter that breaks their co-spherical cells (the
// regular triangulation splits each cube or octahedron arbitrarily; the throats between the pieces have
// coincident power centres, conductances at the ceiling, and join them): within 0.5 % from 1e-4 to 1e-2.
TEST(PoreFlow, LatticePermeabilityIndependentOfJitter) {
  const double a = 0.025;
  for (int kind = 0; kind < 3; ++kind) {
    double lo = 1e300, hi = 0;
    for (double jitter : {1e-4, 1e-3, 1e-2}) {
      Packing p;
      if (kind < 2) {
        const double phi = kind == 0 ? 0.22 : 0.34, l = a * std::cbrt(4 * M_PI / (3 * phi));
        p = densus::testing::cubic_lattice(8, a, l, jitter * a / l, 5);  // its jitter is in spacings
      } else {
        p = densus::testing::fcc_lattice(5, a, a * std::cbrt(16 * M_PI / (3 * 0.6)), jitter, 5);
      }
      const double k = permeability(p, 1.0);
      lo = std::min(lo, k), hi = std::max(hi, k);
    }
    std::printf("lattice %d: k from %.6g to %.6g (%.3f %%)\n", kind, lo, hi, 100 * (hi / lo - 1));
    EXPECT_LT(hi / lo - 1, 0.005) << (kind == 0 ? "SC 0.22" : kind == 1 ? "SC 0.34" : "FCC 0.60");
  }
}

// The reference implementation on the same lattices: YADE 2023.02a's PeriodicFlowEngine (bench/peers/
// permeability.sh, x and z periodic, p = 1 / 0 on no-slip plates, eta = alpha = 1) gives k = 2.434884e-4 m^2
// (SC, phi 0.22) and 5.363425e-5 m^2 (SC, phi 0.34) for 8^3 spheres of radius 0.025 m at a jitter of 1e-3
// radii; densus's network, built from its own triangulation and geometry, gives the same k within 1 %.
TEST(PoreFlow, LatticePermeabilityAsTheReferenceImplementation) {
  const double a = 0.025;
  const double phis[] = {0.22, 0.34}, yade[] = {2.434884e-4, 5.363425e-5};
  for (int c = 0; c < 2; ++c) {
    const double l = a * std::cbrt(4 * M_PI / (3 * phis[c]));
    const Packing p = densus::testing::cubic_lattice(8, a, l, 1e-3 * a / l, 9);
    const double k = permeability(p, 1.0);
    std::printf("SC %.2f: k %.7g, YADE %.7g, ratio %.5f\n", phis[c], k, yade[c], k / yade[c]);
    EXPECT_NEAR(k / yade[c], 1.0, 0.01);
  }
}

// The fluid virial is the periodic Love form: translating the packing across the periodic faces (which
// renumbers pores and wraps particles) leaves it unchanged up to round-off.
TEST(PoreFlow, FluidVirialIndependentOfOrigin) {
  const Packing p = densus::testing::random_packing(400, 0.6, 12);
  const auto v = random_velocities(p.pos.size(), 13);
  const Vec3 plates[2] = {{0, 0.2, 0}, {0.5, -0.4, 0}};
  PoreFlow a = flow(p, FlowParams{});
  a.solve(p.pos, v, p.y_bottom, p.y_top, plates);
  Packing q = p;
  for (auto& x : q.pos) x = q.box.wrap(x + Vec3{0.43 * q.box.Lx, 0, 0.29 * q.box.Lz});
  PoreFlow b = flow(q, FlowParams{});
  b.solve(q.pos, v, q.y_bottom, q.y_top, plates);
  const Mat3 wa = a.virial(), wb = b.virial();
  double scale = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) scale = std::max(scale, std::abs(wa.m[i][j]));
  ASSERT_GT(scale, 0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(wa.m[i][j], wb.m[i][j], 1e-8 * scale) << i << j;
}

// The kept network's staleness measure (fluid.rebuild = "edges"): a rigid translation of every sphere
// (periodic wrap included) changes no pore edge; moving one sphere by d changes its edges by exactly d;
// an affine simple shear of strain g changes an edge by g |dy|, at most g times the largest edge span in y.
TEST(PoreFlow, EdgeChangeMeasuresTheMeshDistortion) {
  const Packing p = densus::testing::random_packing(300, 0.6, 4);
  PoreFlow f = flow(p, FlowParams{});
  std::vector<Vec3> q = p.pos;
  for (Vec3& x : q) x = x + Vec3{0.37 * p.box.Lx, 0, -0.21 * p.box.Lz};  // crosses the periodic faces
  EXPECT_LT(f.edge_change(q), 1e-12 * p.box.Lx);
  q = p.pos;
  const double d = 1e-3;
  q[17] = q[17] + Vec3{0.6 * d, -0.8 * d, 0};
  EXPECT_NEAR(f.edge_change(q), d, 1e-12);
  const double g = 1e-3, ymid = 0.5 * (p.y_bottom + p.y_top);
  double span = 0;  // largest |dy| between two spheres of one pore
  const PoreNetwork& net = f.network();
  for (std::size_t r = 0; r < net.size(); ++r)
    for (std::size_t a = 0; a < 4; ++a)
      for (std::size_t b = a + 1; b < 4; ++b)
        if (net.plate[r][a] < 0 && net.plate[r][b] < 0)
          span = std::max(span, std::abs(f.mesh().vertex_pos[std::size_t(net.vertex[r][a])].y -
                                         f.mesh().vertex_pos[std::size_t(net.vertex[r][b])].y));
  q = p.pos;
  for (Vec3& x : q) x.x += g * (x.y - ymid);
  EXPECT_NEAR(f.edge_change(q), g * span, 1e-12);
}
