// Large and odd requests, through the binary: `densus check` sizes a run of 10^7 spheres without placing them
// and prints what it will need; `densus check` and `densus run` refuse a run whose estimated memory exceeds the
// limit (the machine's memory; DENSUS_MEMORY_LIMIT here, so that a test can cross it with a small run), naming
// the key that sets N with its file and line, and --force runs it anyway; the first line of `densus run` is the
// estimate, and the estimate's bytes are within a factor 2 of the peak resident memory a real run measures.
// In process: the stand-in of setup_without_packing gives the settings and box the built packing gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "ecs/io/scene.hpp"
#include "ecs/run_estimate.hpp"
#include "ecs/settings.hpp"
#include "ecs/setup.hpp"
#include "tests/cli.hpp"
#include "tests/scratch.hpp"

namespace fs = std::filesystem;
using densus::test::quoted;
using densus::test::Result;
using densus::test::shell;

namespace {

// `limit`: DENSUS_MEMORY_LIMIT in bytes; a huge one makes the tests independent of the machine's memory.
std::string densus_cmd(const std::string& args, const std::string& limit = "1e18") {
  return "DENSUS_MEMORY_LIMIT=" + limit + " " + quoted(DENSUS_BINARY) + " " + args;
}

std::string dry_scene() { return quoted(std::string(DENSUS_SOURCE_DIR) + "/scenes/shear_dry.toml"); }

bool has(const Result& r, const std::string& s) { return r.output.find(s) != std::string::npos; }

// The number before " MB" or " GB" after `label` in the output (bytes), NaN when absent.
double bytes_after(const std::string& out, const std::string& label) {
  const auto at = out.find(label);
  if (at == std::string::npos) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(out.c_str() + at + label.size(), &end);
  if (end == out.c_str() + at + label.size()) return std::nan("");
  const std::string unit(end, std::min<std::size_t>(3, std::strlen(end)));
  return unit == " GB" ? v * 1e9 : unit == " MB" ? v * 1e6 : std::nan("");
}

// A scene file whose particles.count is on a known line (4).
const char* small_scene =
    "[scene]\nname = \"small\"\n"
    "[particles]\ncount = 200\nseed = 5\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 1000\n[output]\nprogress = false\n";

}  // namespace

TEST(LargeRun, CheckOfTenMillionSpheresSizesItWithoutPlacingThem) {
  // Building this packing took minutes and 3.4 GB; sizing it draws the radii only.
  const Result r = shell(densus_cmd("check " + dry_scene() + " --set particles.count=10000000"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "particles: 10000000 (generated)")) << r.output;
  EXPECT_TRUE(has(r, "packing: not built")) << r.output;
  EXPECT_TRUE(has(r, "estimated pairs: 3.8e+07")) << r.output;
  const double bytes = bytes_after(r.output, "estimated memory: ");
  EXPECT_GT(bytes, 5e9) << r.output;  // 10^7 spheres and their pairs: GB, not the process alone
  EXPECT_LT(bytes, 5e10) << r.output;
  EXPECT_TRUE(has(r, "estimated time: ")) << r.output;
  EXPECT_TRUE(has(r, "extrapolated beyond the N measured")) << r.output;
  EXPECT_TRUE(has(r, "scene is valid")) << r.output;
}

TEST(LargeRun, MemoryBeyondTheLimitIsRefusedNamingTheKeyAndForceRunsIt) {
  const fs::path d = fresh_scratch_dir("large_refusal");
  std::ofstream(d / "scene.toml") << small_scene;
  const std::string scene = quoted((d / "scene.toml").string());
  const std::string key = (d / "scene.toml").string() + ":4: key 'particles.count': particles.count = 200 needs an "
                          "estimated ";
  // 1 MB: below the process alone, so any run is beyond it.
  Result r = shell(densus_cmd("check " + scene, "1000000"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r, key)) << r.output;
  EXPECT_TRUE(has(r, "more than DENSUS_MEMORY_LIMIT = 1 MB")) << r.output;
  EXPECT_TRUE(has(r, "--force")) << r.output;
  EXPECT_TRUE(has(r, "estimated memory: ")) << "the estimate is printed before the refusal\n" << r.output;
  EXPECT_FALSE(has(r, "scene is valid")) << r.output;

  r = shell(densus_cmd("run " + scene + " --out " + quoted((d / "A").string()) + " --set run.steps=100", "1000000"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_TRUE(has(r, key)) << r.output;
  EXPECT_FALSE(has(r, "preparing")) << "refused before any work\n" << r.output;
  EXPECT_FALSE(fs::exists(d / "A" / "run.h5"));

  r = shell(densus_cmd("check " + scene + " --force", "1000000"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "accepted (--force)")) << r.output;
  EXPECT_TRUE(has(r, "scene is valid")) << r.output;

  r = shell(densus_cmd("run " + scene + " --out " + quoted((d / "B").string()) + " --set run.steps=100 --force",
                       "1000000"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(has(r, "running anyway (--force)")) << r.output;
  EXPECT_TRUE(fs::exists(d / "B" / "summary.json"));

  // Within the limit: no refusal, no warning.
  r = shell(densus_cmd("check " + scene));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(has(r, "--force")) << r.output;
  fs::remove_all(d);
}

TEST(LargeRun, RunSaysWhatItWillDoFirstAndTheEstimateIsWithinTwiceThePeakMemory) {
  const fs::path d = fresh_scratch_dir("large_first_line");
  // N = 1000, the reference scene, 1000 shear steps after its preparation (about 3 s).
  const fs::path a = d / "A";
  const Result r = shell(densus_cmd("run " + dry_scene() + " --out " + quoted(a.string()) + " --set run.steps=1000"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.rfind("shear_dry: 1000 spheres (generated, dry): estimated memory ", 0), 0u)
      << "the first line\n" << r.output;
  EXPECT_TRUE(has(r, "preparation and 1000 shear steps")) << r.output;
  const double estimate = bytes_after(r.output, "estimated memory ");
  std::ifstream in(a / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("peak_rss_bytes") && j["peak_rss_bytes"].is_number()) << j.dump();
  const double peak = j["peak_rss_bytes"].get<double>();
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizer's shadow memory and quarantine are most of the peak here (475 MB against 27 MB seen):
  // the estimate is of the Release process.
  fs::remove_all(d);
  GTEST_SKIP() << "peak RSS of a sanitizer build (" << peak << " B) is not the estimate's";
#endif
  EXPECT_GT(estimate, 0.5 * peak) << "estimate " << estimate << " B, peak " << peak << " B";
  EXPECT_LT(estimate, 2.0 * peak) << "estimate " << estimate << " B, peak " << peak << " B";
  fs::remove_all(d);
}

namespace densus {

TEST(LargeRun, TheStandInGivesTheSettingsAndBoxOfTheBuiltPacking) {
  for (const char* name : {"shear_dry", "shear_lub", "shear_pfv"}) {
    const Scene scene = load_scene_file(std::string(DENSUS_SOURCE_DIR) + "/scenes/" + name + ".toml");
    Settings built = derive_settings(scene), sized = built;
    World wb, ws;
    setup_particles(scene, built, wb);
    const RadiusDraws draws = setup_without_packing(scene, sized, ws);
    EXPECT_EQ(ws.p.size(), 0u) << name;
    EXPECT_EQ(sized.particles, built.particles) << name;
    EXPECT_EQ(draws.n, wb.p.size()) << name;
    EXPECT_EQ(ws.box.Lx, wb.box.Lx) << name;
    EXPECT_EQ(ws.box.Lz, wb.box.Lz) << name;
    EXPECT_EQ(ws.plates[1].y, wb.plates[1].y) << name;
    EXPECT_DOUBLE_EQ(sized.dt, built.dt) << name;
    EXPECT_EQ(sized.dt_limit, built.dt_limit) << name;
    EXPECT_NEAR(sized.shear_rate, built.shear_rate, 1e-12 * built.shear_rate) << name;
    EXPECT_NEAR(sized.viscosity, built.viscosity, 1e-12 * std::max(1.0, built.viscosity)) << name;
    EXPECT_EQ(ws.dt, wb.dt) << name;
  }
}

}  // namespace densus
