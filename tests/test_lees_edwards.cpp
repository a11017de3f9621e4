// Lees-Edwards boundaries (shear.boundary = "lees_edwards", ecs/components/box.hpp): the sheared minimum image
// against a brute-force search over the images; the cell list against an independent O(N^2) search over the
// images at several offsets; a pair across the y faces against the same pair in the bulk (the velocity jump
// of the image, contact and lubrication, explicit and implicit); a uniform shear flow of free spheres
// crossing the faces stays the flow; a lattice in shear sees the same force and torque on every sphere, at
// the faces as inside; the triangulation across the faces; the scene errors. The run's same bits on 1 and 2
// threads and its exact restart: tests/test_determinism.cpp (LeesEdwardsSameBitsAndExactRestart).
#include <gtest/gtest.h>

#include <cmath>

#include "ecs/io/scene.hpp"
#include "ecs/settings.hpp"
#include "flow/triangulation.hpp"
#include "kernels/cell_list.hpp"
#include "kernels/contact.hpp"
#include "kernels/integrate.hpp"
#include "kernels/lees_edwards.hpp"
#include "kernels/lubrication.hpp"
#include "kernels/lubrication_implicit.hpp"
#include "kernels/packing.hpp"
#include "tests/lub_cluster.hpp"

using namespace densus;

namespace {

Box sheared_box(double Lx, double Ly, double Lz, double offset, double speed) {
  Box b{Lx, Lz};
  b.Ly = Ly;
  b.le_offset = offset;
  b.le_speed = speed;
  return b;
}

// The shortest of x_j + (m Lx + k off, k Ly, n Lz) - x_i over |m|, |k|, |n| <= 2, and its k.
struct Nearest {
  Vec3 d;
  int k;
};
Nearest nearest_image(const Box& b, const Vec3& xi, const Vec3& xj) {
  Nearest best{{1e300, 0, 0}, 0};
  for (int k = -2; k <= 2; ++k)
    for (int m = -2; m <= 2; ++m)
      for (int n = -2; n <= 2; ++n) {
        const Vec3 d = xj + Vec3{m * b.Lx + k * b.le_offset, k * b.Ly, n * b.Lz} - xi;
        if (norm2(d) < norm2(best.d)) best = {d, k};
      }
  return best;
}

std::vector<Vec3> random_positions(const Box& b, std::size_t n, uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<Vec3> pos(n);
  for (auto& p : pos) p = {b.Lx * rng.uniform(), b.Ly * rng.uniform(), b.Lz * rng.uniform()};
  return pos;
}

}  // namespace

TEST(LeesEdwards, MinimumImageIsTheNearestShearedImage) {
  for (double off : {0.0, 0.13, 0.5, 0.71, 0.999}) {
    const Box b = sheared_box(1.0, 1.3, 0.9, off * 1.0, 2.5);
    const auto pos = random_positions(b, 200, 7);
    int across = 0;
    for (std::size_t i = 0; i < pos.size(); ++i)
      for (std::size_t j = 0; j < pos.size(); ++j) {
        const Nearest ref = nearest_image(b, pos[i], pos[j]);
        if (norm(ref.d) > 0.4) continue;  // the minimum image is defined within half the shortest period
        const Vec3 raw = pos[j] - pos[i];
        const Vec3 d = b.min_image(raw);
        ASSERT_NEAR(d.x, ref.d.x, 1e-12) << "offset " << off << " pair " << i << " " << j;
        ASSERT_NEAR(d.y, ref.d.y, 1e-12);
        ASSERT_NEAR(d.z, ref.d.z, 1e-12);
        // The image x_j + k (off, Ly) moves at v_j + k V.
        ASSERT_EQ(b.image_vx(raw), ref.k * b.le_speed);
        across += ref.k != 0;
      }
    EXPECT_GT(across, 100);
    // wrap: a point and its sheared image wrap to the same place.
    for (const Vec3& p : pos) {
      const Vec3 a = b.wrap(p + Vec3{b.le_offset + 3 * b.Lx, b.Ly, -b.Lz}), c = b.wrap(p);
      ASSERT_NEAR(a.x, c.x, 1e-12);
      ASSERT_NEAR(a.y, c.y, 1e-12);
      ASSERT_NEAR(a.z, c.z, 1e-12);
    }
  }
}

TEST(LeesEdwards, CellListEqualsBruteForceOverImagesAtSeveralOffsets) {
  const std::size_t n = 2500;
  const auto radii = random_radii(3, n, 0.01, 0.03);
  for (double off : {0.0, 0.05, 0.37, 0.6, 0.9999}) {
    const Box b = sheared_box(0.9, 1.1, 0.8, off * 0.9, 1.0);
    const auto pos = random_positions(b, n, 11);
    for (double skin : {0.0, 0.01}) {
      const auto cells = find_pairs_cells(b, pos, radii, 1.0175, skin);
      PairCandidates ref;  // independent: the three y images, x and z by rounding (not Box::min_image)
      int across = 0;
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = i + 1; j < n; ++j) {
          const double reach = (radii[i] + radii[j]) * 1.0175 + skin;
          const Vec3 raw = pos[j] - pos[i];
          for (int k = -1; k <= 1; ++k) {
            const double dy = raw.y + k * b.Ly;
            if (std::abs(dy) >= reach) continue;
            double dx = raw.x + k * b.le_offset, dz = raw.z;
            dx -= b.Lx * std::round(dx / b.Lx);
            dz -= b.Lz * std::round(dz / b.Lz);
            if (std::sqrt(dx * dx + dy * dy + dz * dz) < reach) {
              ref.i.push_back(uint32_t(i));
              ref.j.push_back(uint32_t(j));
              across += k != 0;
            }
          }
        }
      ASSERT_GT(ref.i.size(), 500u);
      ASSERT_GE(across, 5) << "pairs across the sheared faces";
      EXPECT_EQ(cells.i, ref.i) << "offset " << off << " skin " << skin;
      EXPECT_EQ(cells.j, ref.j) << "offset " << off << " skin " << skin;
      const auto brute = find_pairs_brute(b, pos, radii, 1.0175, skin);
      EXPECT_EQ(brute.i, ref.i);
      EXPECT_EQ(brute.j, ref.j);
    }
  }
}

namespace {

// Two spheres, one pair; the contact kernel then one lubrication step, as the systems run them.
struct TwoSpheres : testing_lub::Cluster {
  std::vector<Vec3> force, torque;
  void evaluate(bool implicit) {
    force.assign(2, {});
    torque.assign(2, {});
    D.assign(2, 0);
    walls.resize(2);
    pairs.lubricated = true;
    rebuild_pairs(pairs, {0}, {1});
    pairs.edge[0] = 1;
    index.build(pairs.i, pairs.j, 2);
    ContactParams cp;
    cp.dt = 1e-5;
    for (int s = 0; s < 2; ++s)  // twice: the second carries the spring (an established contact)
      contact_forces(box, cp, pos, vel, omega, radius, body, contact_spans(pairs));
    LubricationParams lp;
    lp.viscosity = 0.5;
    lp.dt = 1e-5;
    lp.cutoff = 0.5;
    lp.implicit = implicit;
    const LubPairSpans spans{pairs.i,
                             pairs.j,
                             pairs.branch,
                             pairs.gap,
                             pairs.edge,
                             pairs.lub_fn,
                             pairs.f_lub_normal,
                             pairs.f_lub_shear,
                             pairs.t_lub_i,
                             pairs.t_lub_j,
                             pairs.lub_coef,
                             pairs.lub_rate,
                             box.sheared() ? std::span<const double>(pairs.image_vx) : std::span<const double>()};
    const LubStepInput in{vel,  omega,   force, torque, radius,
                          mass, inertia, body,  index,  {pairs.f_contact, pairs.t_contact_i, pairs.t_contact_j},
                          walls};
    lubrication_step(lp, in, spans, D, work);
  }
};

void expect_close(const Vec3& a, const Vec3& b, double scale, const char* what) {
  EXPECT_NEAR(a.x, b.x, 1e-9 * scale) << what;
  EXPECT_NEAR(a.y, b.y, 1e-9 * scale) << what;
  EXPECT_NEAR(a.z, b.z, 1e-9 * scale) << what;
}

}  // namespace

TEST(LeesEdwards, PairAcrossTheFaceFeelsWhatTheSamePairFeelsInTheBulk) {
  const double Lx = 0.5, Ly = 0.6, Lz = 0.5, gd = 3.0, V = gd * Ly, off = 0.173;
  const Box b = sheared_box(Lx, Ly, Lz, off, V);
  const double r = 0.02;
  // Relative geometry and velocities of the pair (j relative to i), in the frame where i sits at y_i.
  const Vec3 l{0.011, -0.035, 0.006};  // |l| ~ 0.0375 < 2r: the spheres touch (h < eps)
  const Vec3 vi{0.1, 0.02, -0.03}, wi{1.0, -2.0, 0.5}, wj{-0.5, 0.3, 2.0};
  const Vec3 dv{-0.05, 0.04, 0.01};
  for (bool implicit : {false, true}) {
    for (const Vec3& ll : {l, l * (1.0 / norm(l)) * (2 * r + 0.004)}) {  // in contact, then a lubricated gap
      // Across: i just above y = 0, j's image below it: j is stored near y = Ly, shifted by +off in x, and moving
      // at its image's velocity + V.
      TwoSpheres across;
      across.box = b;
      const Vec3 xi{0.2, 0.01, 0.25};
      across.add(xi, r, vi, wi);
      across.add(b.wrap(xi + ll), r, vi + dv + Vec3{V, 0, 0}, wj);
      ASSERT_GT(across.pos[1].y, 0.5 * Ly);  // stored at the top: the pair is across the face
      across.evaluate(implicit);
      // Bulk: the same pair at mid-height, both moving with the flow there (Galilean shift gd * Ly / 2).
      TwoSpheres bulk;
      bulk.box = b;
      const Vec3 u{gd * 0.5 * Ly, 0, 0}, xb = xi + Vec3{0, 0.5 * Ly, 0};
      bulk.add(xb, r, vi + u, wi);
      bulk.add(xb + ll, r, vi + dv + u, wj);
      bulk.evaluate(implicit);
      EXPECT_EQ(across.pairs.image_vx[0], -V);
      EXPECT_EQ(bulk.pairs.image_vx[0], 0.0);
      const Pairs &A = across.pairs, &B = bulk.pairs;
      EXPECT_NEAR(A.gap[0], B.gap[0], 1e-12);
      const double fc = std::max(1e-30, norm(B.f_contact[0])), fl = norm(B.f_lub_normal[0] + B.f_lub_shear[0]);
      ASSERT_GT(fl, 0);
      expect_close(A.f_contact[0], B.f_contact[0], fc, "contact force");
      expect_close(A.t_contact_i[0], B.t_contact_i[0], fc * r, "contact torque");
      expect_close(A.f_lub_normal[0], B.f_lub_normal[0], fl, "normal lubrication");
      expect_close(A.f_lub_shear[0], B.f_lub_shear[0], fl, "shear lubrication");
      expect_close(A.t_lub_i[0], B.t_lub_i[0], fl * r, "lubrication torque i");
      expect_close(A.t_lub_j[0], B.t_lub_j[0], fl * r, "lubrication torque j");
    }
  }
}

TEST(LeesEdwards, UniformShearFlowOfFreeSpheresStaysTheFlow) {
  // No forces: every sphere keeps its velocity but for the remap through a y face (v_x - V upward), so
  // v_x - u(y) stays what it was on the unwrapped path, -gd v_y t, u(y) = gd (y - Ly/2) at the wrapped y.
  const double Lx = 1, Ly = 1.2, Lz = 1, gd = 5.0, V = gd * Ly, dt = 1e-3;
  Box b = sheared_box(Lx, Ly, Lz, 0.0, V);
  const auto pos0 = random_positions(b, 400, 5);
  std::vector<Vec3> pos = pos0, vel(pos.size()), omega(pos.size()), zero(pos.size());
  std::vector<double> mass(pos.size(), 1.0), inertia(pos.size(), 1.0);
  std::vector<uint8_t> body(pos.size(), 0);
  for (std::size_t k = 0; k < pos.size(); ++k) vel[k] = {gd * (pos[k].y - 0.5 * Ly), 0.5 * double(k % 3) - 0.5, 0};
  IntegrateParams ip;
  ip.dt = dt;
  int crossings = 0;
  for (int s = 0; s < 500; ++s) {
    b.le_offset = le_advance_offset(b.le_offset, V, dt, Lx);
    const auto before = pos;
    ASSERT_EQ(integrate(b, ip, pos, vel, omega, zero, zero, mass, inertia, body), -1);
    for (std::size_t k = 0; k < pos.size(); ++k) {
      crossings += std::abs(pos[k].y - before[k].y) > 0.5 * Ly;
      ASSERT_GE(pos[k].y, 0);
      ASSERT_LT(pos[k].y, Ly);
      ASSERT_NEAR(vel[k].x - gd * (pos[k].y - 0.5 * Ly), -gd * vel[k].y * (s + 1) * dt, 1e-9)
          << "sphere " << k << " step " << s;
    }
  }
  EXPECT_GT(crossings, 30);
  // The unwrapped displacement (the minimum image of x - x0 with the current offset) is the flow's.
  for (std::size_t k = 0; k < pos.size(); ++k) {
    const Vec3 d = b.min_image(pos[k] - pos0[k]);
    EXPECT_NEAR(d.z, 0, 1e-12);
  }
}

TEST(LeesEdwards, LatticeInShearSameForceAndTorqueOnEverySphere) {
  // A simple cubic lattice of spacing s (surface gap 0.3 a, inside the lubrication cut-off 0.5 a) in the flow
  // u = gd (y - Ly/2), no spin: every sphere has the same surroundings, across the faces too when the
  // offset is a whole number of spacings, so the same lubrication force (zero by symmetry) and torque (not
  // zero: the spheres do not turn with the flow's vorticity).
  const double a = 0.02, s = 2 * a + 0.3 * a, gd = 4.0;
  const int nx = 6, ny = 7, nz = 5;
  const double Lx = nx * s, Ly = ny * s, Lz = nz * s;
  const Box b = sheared_box(Lx, Ly, Lz, 2 * s, gd * Ly);
  std::vector<Vec3> pos, vel, omega;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        pos.push_back({(i + 0.5) * s, (j + 0.5) * s, (k + 0.5) * s});
        vel.push_back({gd * (pos.back().y - 0.5 * Ly), 0, 0});
        omega.push_back({});
      }
  const std::size_t n = pos.size();
  std::vector<double> radius(n, a), mass(n, 4.0 / 3.0 * M_PI * 2500 * a * a * a), inertia(n, 0.4 * mass[0] * a * a);
  std::vector<uint8_t> body(n, 0);
  Pairs pairs;
  pairs.lubricated = true;
  auto cand = find_pairs(b, pos, radius, 1.25, 0.0);
  rebuild_pairs(pairs, std::move(cand.i), std::move(cand.j));
  std::fill(pairs.edge.begin(), pairs.edge.end(), 1);
  PairIndex index;
  index.build(pairs.i, pairs.j, n);
  ContactParams cp;
  contact_forces(b, cp, pos, vel, omega, radius, body, contact_spans(pairs));
  for (uint8_t c : pairs.contact) ASSERT_EQ(c, 0);
  LubricationParams lp;
  lp.viscosity = 1.0;
  lp.cutoff = 0.5;
  lp.implicit = false;
  lp.viscoelastic = false;
  const LubPairSpans spans{pairs.i,       pairs.j,       pairs.branch,       pairs.gap,
                           pairs.edge,    pairs.lub_fn,  pairs.f_lub_normal, pairs.f_lub_shear,
                           pairs.t_lub_i, pairs.t_lub_j, pairs.lub_coef,     pairs.lub_rate,
                           pairs.image_vx};
  std::vector<double> D(n, 0);
  lubrication_coefficients_pass(lp, radius, mass, inertia, body, spans);
  lubrication_rates(index, pairs.lub_rate, D);
  std::fill(D.begin(), D.end(), 0.0);  // unscaled forces
  lubrication_forces(lp, vel, omega, radius, body, D, spans);
  WallContacts walls;
  walls.resize(n);
  std::vector<Vec3> force(n), torque(n);
  const PairForceTerm terms[] = {{pairs.f_lub_normal, {}, {}}, {pairs.f_lub_shear, pairs.t_lub_i, pairs.t_lub_j}};
  gather_forces(pairs.i, index, terms, walls, force, torque);
  EXPECT_EQ(pairs.size(), n * 3);  // 6 face neighbours each
  double fmax = 0;
  for (std::size_t q = 0; q < pairs.size(); ++q) fmax = std::max(fmax, norm(pairs.f_lub_shear[q]));
  ASSERT_GT(fmax, 0);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_LT(norm(force[k]), 1e-9 * fmax) << "sphere " << k << " at y = " << pos[k].y;
    EXPECT_LT(norm(torque[k] - torque[n / 2]), 1e-9 * fmax * a) << "sphere " << k << " at y = " << pos[k].y;
  }
  EXPECT_GT(norm(torque[0]), 1e-3 * fmax * a);  // the strain part of the flow loads the spins
}

TEST(LeesEdwards, TriangulationEdgesCloseAcrossTheShearedFaces) {
  // The sheared periodic point set translated as a whole (spheres wrapped through the faces with their x
  // shift) is the same set: its regular triangulation has the same edges, across the y faces included.
  const auto radii = random_radii(9, 500, 0.015, 0.035);
  for (double off : {0.0, 0.31}) {
    const Box b = sheared_box(0.55, 0.6, 0.55, off * 0.55, 1.0);
    const auto pos = random_loose_packing(21, radii, b, 0, b.Ly);
    const TriangulationEdges e = triangulation_edges(b, pos, radii, 0, b.Ly);
    int across = 0;
    for (std::size_t q = 0; q < e.i.size(); ++q) across += b.y_periods((pos[e.j[q]] - pos[e.i[q]]).y) != 0;
    EXPECT_GT(across, 20);
    EXPECT_GT(e.i.size(), 5 * radii.size());
    for (const Vec3 t : {Vec3{0, 0.23, 0}, Vec3{0.1, -0.41, 0.2}}) {
      std::vector<Vec3> moved(pos.size());
      for (std::size_t k = 0; k < pos.size(); ++k) moved[k] = b.wrap(pos[k] + t);
      const TriangulationEdges m = triangulation_edges(b, moved, radii, 0, b.Ly);
      EXPECT_EQ(m.i, e.i) << "offset " << off;
      EXPECT_EQ(m.j, e.j) << "offset " << off;
    }
  }
}

Scene le_scene(std::initializer_list<const char*> sets) {
  Scene s = load_scene_text(
      "[particles]\ncount = 300\nseed = 4\n[shear]\nboundary = \"lees_edwards\"\ninertial_number = 0.1\n"
      "[fluid]\nviscous_number = 0.1\n",
      "le.toml");
  for (const char* a : sets) s.set(a);
  return s;
}

// The run's same bits on 1 and 2 threads and its exact restart: tests/test_determinism.cpp.
TEST(LeesEdwards, SceneErrors) {
  Scene bad = le_scene({"fluid.coupling=true"});
  EXPECT_THROW(derive_settings(bad), SceneError);
  Scene typo = le_scene({"shear.boundary=\"lees-edwards\""});
  try {
    derive_settings(typo);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("shear.boundary"), std::string::npos) << e.what();
  }
}
