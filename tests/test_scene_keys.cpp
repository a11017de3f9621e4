// Every scene key reaches the Settings: bound to the one member its schema entry names (KeySpec::fill), or
// derived by hand in derive_settings or derive_from_particles, and then listed here with a value that changes
// the settings the run starts from.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/settings.hpp"
#include "ecs/setup.hpp"
#include "ecs/world.hpp"

using namespace densus;

namespace {

// The settings as the run's set-up completes them; a generated packing is sized, not placed.
Settings settled(const Scene& s) {
  Settings t = derive_settings(s);
  if (t.generated) {
    World w;
    setup_without_packing(s, t, w);
  }
  return t;
}

Scene base_scene() { return load_scene_text("[run]\nblocks = 10\n", "keys.toml"); }

// A valid value of a bound key other than its default.
Value other_value(const KeySpec& k) {
  const Value def = Scene{}.value(k.key);
  if (k.type == KeyType::boolean) return !std::get<bool>(def);
  const double d = k.type == KeyType::integer ? double(std::get<int64_t>(def)) : std::get<double>(def);
  for (double c : {d * 0.5, d * 1.5, d + 1, d - 1, 0.5 * (k.min + k.max), k.min, k.max}) {
    if (k.type == KeyType::integer) c = std::round(c);
    if (std::isfinite(c) && c >= k.min && c <= k.max && c != d) {
      if (k.type == KeyType::integer) return int64_t(c);
      return c;
    }
  }
  ADD_FAILURE() << k.key << ": no other value in its range";
  return def;
}

// The derived keys, each with the assignments that make it matter and a value to set it to.
struct DerivedKey {
  const char* key;
  std::vector<const char*> context;
  const char* value;
};
const std::vector<DerivedKey>& derived_keys() {
  static const std::vector<DerivedKey> keys = {
      {"scene.name", {}, "other"},
      {"particles.count", {}, "200"},
      {"particles.file", {}, "spheres.csv"},
      {"particles.inline", {}, "[[0.5, 0.5, 0.5, 0.02]]"},
      {"contact.friction_deg", {}, "20"},
      {"time.dt", {}, "1e-6"},
      {"prepare.friction_deg", {}, "20"},
      {"shear.shear_rate", {}, "2"},
      {"shear.inertial_number", {}, "0.01"},
      {"shear.boundary", {}, "lees_edwards"},
      {"shear.rate_control", {}, "rate"},
      {"run.strain", {}, "3"},
      {"run.steps", {}, "100"},
      {"fluid.viscosity", {}, "0.01"},
      {"fluid.viscous_number", {}, "0.01"},
      {"fluid.coupling", {"fluid.viscosity=0.01"}, "true"},
      {"fluid.viscous_stress", {"fluid.viscosity=0.01"}, "false"},
      {"fluid.bottom", {}, "pressure"},
      {"fluid.top", {}, "no_flux"},
      {"fluid.rebuild", {}, "edges"},
      {"lubrication.pairs", {"fluid.viscosity=0.01"}, "triangulation"},
      {"lubrication.cutoff", {"fluid.viscosity=0.01"}, "0.3"},
      {"lubrication.regularisation", {}, "shift"},
      {"lubrication.integration", {}, "explicit"},
  };
  return keys;
}

}  // namespace

// Each bound key fills a member of its own: its value changes the settings, its default restores them, and no
// other bound key writes that member.
TEST(SceneKeys, BoundKeysFillOneMemberEach) {
  const Settings base = derive_settings(base_scene());
  std::vector<const KeySpec*> bound;
  for (const auto& k : scene_schema())
    if (k.fill) bound.push_back(&k);
  for (const KeySpec* k : bound) {
    ASSERT_TRUE(k->def[0]) << k->key << " is bound but has no default";
    Settings changed = base;
    k->fill(changed, other_value(*k));
    EXPECT_NE(changed, base) << k->key << ": its value does not reach the settings";
    Settings back = changed;
    k->fill(back, Scene{}.value(k->key));
    EXPECT_EQ(back, base) << k->key << ": its default does not restore the settings";
    for (const KeySpec* j : bound) {
      if (j == k) continue;
      Settings other = changed;
      j->fill(other, Scene{}.value(j->key));
      EXPECT_NE(other, base) << k->key << " and " << j->key << " fill the same member";
    }
  }
}

// Each key without a member is derived, listed here, and changes the settings when set.
TEST(SceneKeys, DerivedKeysAreRead) {
  std::set<std::string> listed;
  for (const auto& d : derived_keys()) listed.insert(d.key);
  for (const auto& k : scene_schema()) {
    if (!k.fill) EXPECT_TRUE(listed.count(k.key)) << k.key << " is derived: give it a value in derived_keys()";
  }
  for (const auto& d : derived_keys()) {
    const KeySpec* spec = find_key(d.key);
    ASSERT_TRUE(spec) << d.key << " is not a scene key";
    EXPECT_FALSE(spec->fill) << d.key << " is bound to a member: drop it from derived_keys()";
    Scene before = base_scene();
    for (const char* c : d.context) before.set(c);
    Scene after = before;
    after.set(std::string(d.key) + "=" + d.value);
    EXPECT_NE(settled(after), settled(before)) << d.key << " = " << d.value << " does not change the settings";
  }
}
