// Bad scenes get errors naming the file, the line and the key; --set follows the schema.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"

using namespace densus;

namespace {
std::string error_of(const std::string& text) {
  try {
    const Scene s = load_scene_text(text, "bad.toml");
    Simulation sim(s, RunOptions{});
    sim.setup_particles();
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scene, UnknownKeyNamesFileLineAndKey) {
  const std::string e = error_of("[contact]\nroughness = 0.03\nfrictoin_deg = 30\n");
  EXPECT_NE(e.find("bad.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("contact.frictoin_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'contact.friction_deg'"), std::string::npos) << e;
  EXPECT_NE(error_of("[contakt]\nroughness = 0.03\n").find("bad.toml:1"), std::string::npos);
  const std::string moved = error_of("[shear]\nstrain = 2\n");  // a key of [run] under [shear]
  EXPECT_NE(moved.find("bad.toml:2: key 'shear.strain': unknown key (did you mean 'run.strain'?"), std::string::npos)
      << moved;
}

TEST(Scene, WrongTypeAndRange) {
  std::string e = error_of("\n[particles]\ncount = \"many\"\n");
  EXPECT_NE(e.find("bad.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  e = error_of("[particles]\nradius_min = -0.01\n");
  EXPECT_NE(e.find("bad.toml:2: key 'particles.radius_min'"), std::string::npos) << e;
  EXPECT_NE(e.find("out of range"), std::string::npos) << e;
  e = error_of("[particles]\ncount = 1.5\n");
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
  e = error_of("[run]\nstrain = 3\nsteps = 10\n");
  EXPECT_NE(e.find("alternatives"), std::string::npos) << e;
  e = error_of("[particles]\ncount = 10\n[[box]]\nx = 1\n");
  EXPECT_FALSE(e.empty());
  e = error_of("[particles\ncount = 10\n");
  EXPECT_NE(e.find("bad.toml:1"), std::string::npos) << e;
}

TEST(Scene, ExplicitParticleErrorsNameTheRow) {
  const std::string box = "[box]\nlength_x = 1.0\nheight = 1.0\n";
  std::string e = error_of("[particles]\ninline = [[0.5, 0.5, 0.5, 0.1], [0.2, 0.5, 0.5, -0.1]]\n" + box);
  EXPECT_NE(e.find("bad.toml:2: key 'particles.inline': row 1: radius must be > 0"), std::string::npos) << e;
  e = error_of("[particles]\ninline = [[0.5, 0.5, 0.5]]\n" + box);
  EXPECT_NE(e.find("expected 4, 7 or 10 numbers"), std::string::npos) << e;
  e = error_of("[particles]\ninline = [[0.5, 0.95, 0.5, 0.1]]\n" + box);
  EXPECT_NE(e.find("crosses a plate"), std::string::npos) << e;
}

TEST(Scene, TimeStepAboveStableLimitIsRejected) {
  const std::string e = error_of(
      "[particles]\ninline = [[0.5, 0.5, 0.5, 0.025]]\n[box]\nlength_x = 1.0\nheight = 1.0\n[time]\ndt = 0.01\n");
  EXPECT_NE(e.find("bad.toml:7: key 'time.dt'"), std::string::npos) << e;
  EXPECT_NE(e.find("exceeds the stable limit"), std::string::npos) << e;
}

TEST(Scene, SetOverridesAndReplacesAlternatives) {
  Scene s = load_scene_text("[shear]\ninertial_number = 0.1\n[run]\nstrain = 2\n", "a.toml");
  s.set("shear.shear_rate=3.5");
  EXPECT_FALSE(s.has("shear.inertial_number"));
  EXPECT_DOUBLE_EQ(s.real("shear.shear_rate"), 3.5);
  s.set("run.steps=100");
  EXPECT_FALSE(s.has("run.strain"));
  s.set("lubrication.pairs=triangulation");
  EXPECT_EQ(s.text("lubrication.pairs"), "triangulation");
  EXPECT_THROW(s.set("run.stepz=1"), SceneError);
  EXPECT_THROW(s.set("run.steps=abc"), SceneError);
  EXPECT_THROW(s.set("run.steps"), SceneError);
  // The resolved scene round-trips through its TOML text (what run.h5 stores for restarts).
  const Scene back = load_scene_text(s.to_toml(), "round.toml");
  EXPECT_DOUBLE_EQ(back.real("shear.shear_rate"), 3.5);
  EXPECT_EQ(back.integer("run.steps"), 100);
  EXPECT_FALSE(back.has("run.strain"));
  EXPECT_EQ(back.to_toml(), s.to_toml());
}

TEST(Scene, ReadmeDocumentsEveryKeyAndReferenceScenesLoad) {
  std::ifstream in(std::string(DENSUS_SOURCE_DIR) + "/scenes/README.md");
  std::stringstream buf;
  buf << in.rdbuf();
  for (const auto& k : scene_schema())
    EXPECT_NE(buf.str().find(std::string("`") + k.key + "`"), std::string::npos) << k.key << " is undocumented";
  const Scene s = load_scene_file(std::string(DENSUS_SOURCE_DIR) + "/scenes/shear_dry.toml");
  EXPECT_EQ(s.integer("particles.count"), 1000);
  EXPECT_DOUBLE_EQ(s.real("shear.inertial_number"), 0.005);
}
