// Minimum image across both periodic axes, wrapping, and the exact rotations used by the springs.
#include <gtest/gtest.h>

#include "ecs/world.hpp"
#include "kernels/packing.hpp"

using namespace densus;

TEST(Box, MinimumImageAcrossBothPeriodicAxes) {
  const Box box{2.0, 3.0};
  // Points near opposite faces in x and in z: the image distance is the short way round.
  const Vec3 a{0.05, 0.4, 2.95}, b{1.97, 0.1, 0.02};
  const Vec3 d = box.min_image(b - a);
  EXPECT_NEAR(d.x, -0.08, 1e-12);
  EXPECT_NEAR(d.y, -0.3, 1e-12);  // y is bounded by plates, never wrapped
  EXPECT_NEAR(d.z, 0.07, 1e-12);
  // For random vectors the image lies within half a box and differs by whole periods.
  SplitMix64 rng(7);
  for (int k = 0; k < 10000; ++k) {
    const Vec3 v{20 * (rng.uniform() - 0.5), 20 * (rng.uniform() - 0.5), 20 * (rng.uniform() - 0.5)};
    const Vec3 m = box.min_image(v);
    ASSERT_LE(std::abs(m.x), 1.0 + 1e-12);
    ASSERT_LE(std::abs(m.z), 1.5 + 1e-12);
    ASSERT_EQ(m.y, v.y);
    ASSERT_NEAR(std::remainder(v.x - m.x, 2.0), 0.0, 1e-9);
    ASSERT_NEAR(std::remainder(v.z - m.z, 3.0), 0.0, 1e-9);
  }
}

TEST(Box, WrapKeepsPointsInTheCell) {
  const Box box{2.0, 3.0};
  const Vec3 w = box.wrap({-0.5, 7.0, 6.5});
  EXPECT_NEAR(w.x, 1.5, 1e-12);
  EXPECT_EQ(w.y, 7.0);
  EXPECT_NEAR(w.z, 0.5, 1e-12);
}

TEST(Rotation, RodriguesAndMinimalRotation) {
  const Vec3 v{0.3, -1.2, 0.7};
  const Vec3 u = Vec3{1, 2, 2} / 3.0;
  const Vec3 r = rotate(v, u, 0.7);
  EXPECT_NEAR(norm(r), norm(v), 1e-14);
  EXPECT_NEAR(dot(r, u), dot(v, u), 1e-14);  // the axial part is kept
  const Vec3 a = Vec3{1, 0, 0}, b = Vec3{0.6, 0.8, 0};
  const Vec3 t = rotate_a_to_b(a, a, b);
  EXPECT_NEAR(t.x, b.x, 1e-14);
  EXPECT_NEAR(t.y, b.y, 1e-14);
  const Vec3 z = rotate_a_to_b(Vec3{0, 0, 1}, a, b);  // the common normal does not move
  EXPECT_NEAR(z.z, 1.0, 1e-14);
  // Against the trigonometric Rodrigues form, for a general vector and a large angle.
  const Vec3 a2 = Vec3{1, 2, -1} / norm(Vec3{1, 2, -1}), b2 = Vec3{-0.5, 1, 2} / norm(Vec3{-0.5, 1, 2});
  const Vec3 axis = cross(a2, b2) / norm(cross(a2, b2));
  const Vec3 ref = rotate(v, axis, std::acos(dot(a2, b2)));
  EXPECT_NEAR(norm(rotate_a_to_b(v, a2, b2) - ref), 0.0, 1e-14);
  // Cayley rotation: exact norm, angle error theta^3/12.
  const Vec3 small = rotate_small(v, u, 1e-2);
  EXPECT_NEAR(norm(small), norm(v), 1e-15);
  EXPECT_NEAR(norm(small - rotate(v, u, 2 * std::atan(0.5e-2))), 0.0, 1e-15);
}

#include "kernels/stress.hpp"

TEST(Stress, SlabVolumeOfSpheres) {
  const std::vector<Vec3> pos{{0, 0.5, 0}, {0, 2.0, 0}};
  const std::vector<double> r{0.3, 0.2};
  // whole spheres inside
  EXPECT_NEAR(solid_volume_in_slab(pos, r, 0, 3), solid_volume(r), 1e-14);
  // the slab through the first centre keeps half of it; the second is outside
  EXPECT_NEAR(solid_volume_in_slab(pos, r, 0.5, 1.5), 0.5 * 4.0 / 3.0 * M_PI * 0.027, 1e-14);
  // a cap of height c: pi c^2 (3r - c)/3
  const double c = 0.1;
  EXPECT_NEAR(solid_volume_in_slab(pos, r, 0.8 - c, 1.0), M_PI * c * c * (3 * 0.3 - c) / 3, 1e-14);
}
