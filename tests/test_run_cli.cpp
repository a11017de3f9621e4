// `densus run` as a user drives it, through the binary: a run already in --out is never replaced unasked
// (a second run and a restart into the same directory are refused, --overwrite replaces), and the exit codes
// and messages that say so.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/cli.hpp"

namespace fs = std::filesystem;
using densus::test::quoted;
using densus::test::Result;
using densus::test::shell;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("densus_runcli_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string densus_cmd(const std::string& args) { return quoted(DENSUS_BINARY) + " " + args; }

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(bytes(dir / "summary.json")); }

// A 1-D int64 dataset of an HDF5 file (empty when absent).
std::vector<int64_t> read_steps(const fs::path& file, const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::vector<int64_t> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  if (d >= 0) {
    const hid_t s = H5Dget_space(d);
    out.resize(std::size_t(H5Sget_simple_extent_npoints(s)));
    if (!out.empty() && H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return out;
}

const char* dry_scene =
    "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.05\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 100\n[output]\nprogress = false\n";

}  // namespace

TEST(RunCli, AFinishedRunIsNeverOverwritten) {
  const fs::path d = scratch("overwrite");
  std::ofstream(d / "scene.toml") << dry_scene;
  const fs::path a = d / "A";
  const std::string scene = quoted((d / "scene.toml").string());
  Result r = shell(densus_cmd("run " + scene + " --out " + quoted(a.string()) + " --quiet --set run.steps=200"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string h5 = bytes(a / "run.h5"), json = bytes(a / "summary.json");
  ASSERT_EQ(summary(a)["steps"], 200);

  // A second run into the same directory: refused before any work, naming the directory and --overwrite.
  r = shell(densus_cmd("run " + scene + " --out " + quoted(a.string()) + " --set run.steps=400"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(a.string() + " already holds a run (run.h5, summary.json)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--overwrite"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--out " + a.string() + "-2"), std::string::npos) << "a fresh directory\n" << r.output;
  EXPECT_EQ(r.output.find("preparing"), std::string::npos) << "no work before the refusal\n" << r.output;
  EXPECT_EQ(bytes(a / "run.h5"), h5);
  EXPECT_EQ(bytes(a / "summary.json"), json);

  // A restart continued into the directory it comes from: refused too (its frames would go), whichever
  // way --restart names the run.
  for (const fs::path& from : {a, a / "run.h5", a / "restart.h5"}) {
    r = shell(densus_cmd("run --restart " + quoted(from.string()) + " --out " + quoted(a.string()) + " --set run.steps=400"));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("holds the run that --restart continues"), std::string::npos) << from << "\n" << r.output;
    EXPECT_NE(r.output.find("--out " + a.string() + "-2"), std::string::npos) << r.output;
    EXPECT_EQ(bytes(a / "run.h5"), h5);
    EXPECT_EQ(bytes(a / "summary.json"), json);
  }
  // ... and into the directory the message proposes, it continues (both legs' observables in its run.h5).
  r = shell(densus_cmd("run --restart " + quoted(a.string()) + " --out " + quoted(a.string() + "-2") +
                   " --quiet --set run.steps=400"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(summary(fs::path(a.string() + "-2"))["steps"], 400);
  EXPECT_EQ(bytes(a / "run.h5"), h5);

  // A summary.json alone (run.h5 moved away) is a run too.
  fs::path b = d / "B";
  fs::create_directories(b);
  fs::copy_file(a / "summary.json", b / "summary.json");
  r = shell(densus_cmd("run " + scene + " --out " + quoted(b.string()) + " --quiet --set run.steps=200"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(b.string() + " already holds a run (summary.json)"), std::string::npos) << r.output;

  // --overwrite replaces: the new run's summary, its own run.xdmf; a restart in place with --overwrite
  // continues from the state it replaces.
  r = shell(densus_cmd("run " + scene + " --out " + quoted(a.string()) + " --quiet --overwrite --set run.steps=300"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(summary(a)["steps"], 300);
  EXPECT_TRUE(fs::exists(a / "run.xdmf"));
  r = shell(densus_cmd("run --restart " + quoted(a.string()) + " --out " + quoted(a.string()) +
                   " --quiet --overwrite --set run.steps=500"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(summary(a)["steps"], 500);
  const auto frames = read_steps(a / "run.h5", "particles/grains/position/step");
  ASSERT_FALSE(frames.empty());
  EXPECT_GT(frames.front(), 300) << "the new leg's frames follow the replaced state";
  EXPECT_EQ(read_steps(a / "run.h5", "observables/mu/step").front(), 0) << "the observables of both legs";
  fs::remove_all(d);
}
