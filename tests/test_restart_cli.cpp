// Crash safety and exactness through the `densus` binary alone: a restart on another
// thread count continues bit-identically; an unwritable or full output directory is a clear error, and
// what was written before it stays readable. Restarts keep their provenance: keys that made the state are
// refused, changed physics is announced and starts a new window, a passed strain is refused, the first leg's
// frames stay reachable, and a run that cannot be continued says why. run.h5 is read with the HDF5 C API (no
// densus headers).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/cli.hpp"

namespace fs = std::filesystem;
using densus::test::Result;
using densus::test::shell;

namespace {

std::string densus_cmd(const std::string& args) { return std::string(DENSUS_BINARY) + " " + args + " --quiet"; }

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("densus_cli_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// One dataset of run.h5 as raw 8-byte words (doubles or int64) with its dims.
template <class T>
std::vector<T> read(const fs::path& file, const std::string& path, std::vector<hsize_t>* dims = nullptr) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) throw std::runtime_error("cannot open " + file.string());
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  std::vector<T> out;
  if (d >= 0) {
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> ext(std::max(H5Sget_simple_extent_ndims(s), 0));
    H5Sget_simple_extent_dims(s, ext.data(), nullptr);
    hsize_t count = 1;
    for (hsize_t x : ext) count *= x;
    out.resize(count);
    const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    if (count && H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
    if (dims) *dims = ext;
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  if (d < 0) throw std::runtime_error(file.string() + ": no dataset " + path);
  return out;
}

const char* dry_scene =
    "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.05\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\nenergy_budget = true\n";
// The full pair model on triangulation edges: Maxwell states and edges must carry over too.
const char* lub_scene =
    "[particles]\ncount = 200\nseed = 5\n[shear]\ninertial_number = 0.05\n[fluid]\nviscous_number = 0.2\n"
    "[lubrication]\npairs = \"triangulation\"\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\nenergy_budget = true\n";
// The same with the plates' speed reset to gammadot H at every step (shear.rate_control = "rate").
const char* rate_scene =
    "[particles]\ncount = 200\nseed = 5\n[shear]\ninertial_number = 0.05\nrate_control = \"rate\"\n"
    "[fluid]\nviscous_number = 0.2\n[lubrication]\npairs = \"triangulation\"\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\nenergy_budget = true\n";

// Run A to 2n on 2 threads; run B to n on 1 thread and restart it to 2n on 2 threads: every particle frame
// of the restarted run equals A's at the same step, bit for bit.
void expect_thread_count_restart_exact(const char* scene_text, const std::string& name, int n) {
  const fs::path d = scratch(name);
  std::ofstream(d / "scene.toml") << scene_text;
  const std::string scene = (d / "scene.toml").string();
  const std::string n1 = " --set run.steps=" + std::to_string(n), n2 = " --set run.steps=" + std::to_string(2 * n);
  Result r = shell(densus_cmd("run " + scene + " --out " + (d / "A").string() + " --threads 2" + n2));
  ASSERT_EQ(r.status, 0) << r.output;
  r = shell(densus_cmd("run " + scene + " --out " + (d / "B1").string() + " --threads 1" + n1));
  ASSERT_EQ(r.status, 0) << r.output;
  r = shell(densus_cmd("run --restart " + (d / "B1" / "run.h5").string() + " --out " + (d / "B2").string() +
                       " --threads 2" + n2));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto stepsA = read<int64_t>(d / "A" / "run.h5", "particles/grains/position/step");
  const auto stepsB = read<int64_t>(d / "B2" / "run.h5", "particles/grains/position/step");
  ASSERT_GE(stepsB.size(), 2u);
  EXPECT_EQ(stepsB.back(), stepsA.back());
  for (const char* field : {"position", "velocity", "angular_velocity", "force"}) {
    std::vector<hsize_t> dimsA, dimsB;
    const auto a = read<double>(d / "A" / "run.h5", std::string("particles/grains/") + field + "/value", &dimsA);
    const auto b = read<double>(d / "B2" / "run.h5", std::string("particles/grains/") + field + "/value", &dimsB);
    const std::size_t frame = a.size() / stepsA.size();
    for (std::size_t kb = 0; kb < stepsB.size(); ++kb) {
      const auto it = std::find(stepsA.begin(), stepsA.end(), stepsB[kb]);
      ASSERT_NE(it, stepsA.end()) << "step " << stepsB[kb] << " is not in the uninterrupted run";
      const std::size_t ka = std::size_t(it - stepsA.begin());
      EXPECT_EQ(std::memcmp(&a[ka * frame], &b[kb * frame], frame * sizeof(double)), 0)
          << field << " differs at step " << stepsB[kb];
    }
  }
  // The observables the restarted run records after the restart agree bitwise too.
  // (the energy budget's sums included: the restart state carries them, ecs/systems/energy.cpp)
  for (const char* obs : {"sigma_xy", "phi", "shear_rate", "kinetic_energy", "work_plates", "dissipation_slip",
                          "dissipation_lub", "energy_residual"}) {
    const std::string p = std::string("observables/") + obs;
    const auto sa = read<int64_t>(d / "A" / "run.h5", p + "/step");
    const auto sb = read<int64_t>(d / "B2" / "run.h5", p + "/step");
    ASSERT_FALSE(sa.empty()) << obs;
    const auto va = read<double>(d / "A" / "run.h5", p + "/value");
    const auto vb = read<double>(d / "B2" / "run.h5", p + "/value");
    ASSERT_EQ(sa, sb) << obs;
    EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)), 0) << obs;
  }
  fs::remove_all(d);
}

}  // namespace

TEST(RestartCli, OtherThreadCountContinuesBitIdentically) { expect_thread_count_restart_exact(dry_scene, "dry", 600); }

TEST(RestartCli, LubricatedOtherThreadCountContinuesBitIdentically) {
  expect_thread_count_restart_exact(lub_scene, "lub", 400);
}

TEST(RestartCli, RateControlledOtherThreadCountContinuesBitIdentically) {
  expect_thread_count_restart_exact(rate_scene, "rate", 400);
}

TEST(RestartCli, UnwritableOutputDirectoryIsRefusedAtOnce) {
  const fs::path d = scratch("unwritable");
  std::ofstream(d / "scene.toml") << dry_scene;
  std::ofstream(d / "file") << "x";
  // Not --quiet: "preparing" on the output would show that work began before the check.
  auto run = [&](const fs::path& out) {
    return shell(std::string(DENSUS_BINARY) + " run " + (d / "scene.toml").string() + " --out " + out.string());
  };
  // The output path runs through a regular file: nothing can be created there, for root neither.
  Result r = run(d / "file" / "out");
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_LT(r.status, 128) << "densus crashed: " << r.output;
  EXPECT_NE(r.output.find((d / "file" / "out").string()), std::string::npos) << "name the directory\n" << r.output;
  EXPECT_EQ(r.output.find("preparing"), std::string::npos) << "no work before the check\n" << r.output;
  // An existing directory on a read-only file system (a remounted tmpfs; needs root).
  const fs::path mnt = d / "ro";
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << "): the read-only case needs root";
  fs::create_directories(mnt / "out");
  ASSERT_EQ(mount("tmpfs", mnt.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=64k"), 0) << std::strerror(errno);
  r = run(mnt / "out");
  umount2(mnt.c_str(), MNT_DETACH);
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_LT(r.status, 128) << "densus crashed: " << r.output;
  EXPECT_NE(r.output.find((mnt / "out" / "run.h5").string()), std::string::npos) << "name the file\n" << r.output;
  EXPECT_EQ(r.output.find("preparing"), std::string::npos) << "no work before the check\n" << r.output;
  fs::remove_all(d);
}

// A full output directory: a 1.5 MB tmpfs (needs root and mount permission; skipped otherwise). A run that
// writes several MB must stop with an error naming run.h5 and the cause, not crash, and the run.h5 written
// before the disk filled must open (the free space is checked before each snapshot: HDF5 has no journal).
// (Before: exit status 0 after silently failed writes, then SIGSEGV in H5F__close_cb at exit, run.h5
// unreadable, summary.json empty.) 1.5 MB: the preparation's restart state (0.27 MB) and the first snapshot (frames,
// the observables' first chunks, about 0.5 MB, and restart.h5) fit, the later ones do not.
TEST(RestartCli, FullOutputDirectoryIsAClearErrorAndKeepsWhatWasWritten) {
  const fs::path d = scratch("full");
  const fs::path mnt = d / "mnt";
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1536k") != 0)
    GTEST_SKIP() << "cannot mount a 1.5 MB tmpfs here (" << std::strerror(errno) << "): needs root";
  std::ofstream(d / "scene.toml") << dry_scene;
  const fs::path out = mnt / "out";
  const Result r = shell(densus_cmd("run " + (d / "scene.toml").string() + " --out " + out.string() +
                                    " --threads 2 --set run.steps=3000 --set run.snapshot_interval=100"));
  EXPECT_NE(r.status, 0) << r.output;
  EXPECT_LT(r.status, 128) << "densus crashed (signal " << r.status - 128 << "): " << r.output;
  EXPECT_NE(r.output.find("run.h5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "run.h5"));
  EXPECT_NO_THROW(read<int64_t>(out / "run.h5", "particles/grains/position/step"))
      << "what was written before the disk filled must stay readable";
  EXPECT_NO_THROW(read<double>(out / "restart.h5", "restart/pos")) << "the last complete restart state stays";
  std::ifstream summary(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"status\": \"failed\""), std::string::npos) << text;
  EXPECT_NE(text.find("No space left on device"), std::string::npos) << text;
  umount2(mnt.c_str(), MNT_DETACH);
  fs::remove_all(d);
}

namespace {
// A first leg of the dry scene to `strain` (averaged from 0.1), for the restart tests below.
fs::path first_leg(const fs::path& d, const std::string& strain) {
  std::ofstream(d / "scene.toml") << dry_scene;
  const Result r = shell(densus_cmd("run " + (d / "scene.toml").string() + " --out " + (d / "A").string() +
                                    " --threads 1 --set run.strain=" + strain + " --set run.average_from_strain=0.1"));
  EXPECT_EQ(r.status, 0) << r.output;
  return d / "A";
}

nlohmann::json summary_of(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

// A string attribute of /history.
std::string history_attr(const fs::path& file, const char* name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::string out;
  const hid_t a = f >= 0 ? H5Aopen_by_name(f, "/history", name, H5P_DEFAULT, H5P_DEFAULT) : -1;
  if (a >= 0) {
    const hid_t t = H5Aget_type(a);
    if (H5Tis_variable_str(t) > 0) {
      char* s = nullptr;
      if (H5Aread(a, t, &s) >= 0 && s) out = s;
      H5free_memory(s);
    } else {
      out.resize(H5Tget_size(t));
      H5Aread(a, t, out.data());
      out.resize(std::strlen(out.c_str()));
    }
    H5Tclose(t);
    H5Aclose(a);
  }
  if (f >= 0) H5Fclose(f);
  return out;
}
}  // namespace

// Keys that made the saved state cannot change on a restart: the particle set, the box, the contact law, and
// past the preparation its keys. Each is refused (exit 2) naming the key, the stored and the asked value, before
// any output is written; `densus check --restart` refuses them too.
TEST(RestartCli, KeysThatMadeTheStateAreRefused) {
  const fs::path d = scratch("fixed");
  const fs::path a = first_leg(d, "0.3");
  const std::string from = (a / "run.h5").string();
  const std::pair<const char*, const char*> cases[] = {
      {"particles.count=100", "key 'particles.count': cannot change on a restart (300 in "},
      {"box.aspect=2", "key 'box.aspect': cannot change on a restart (1.5 in "},
      {"contact.friction_deg=20", "key 'contact.friction_deg': cannot change on a restart (30 in "},
      {"prepare.damping=0.2", "key 'prepare.damping': cannot change on a restart (0.4 in "},
      {"fluid.viscosity=1", "the fluid cannot appear on a restart"},
  };
  for (const auto& [set, want] : cases) {
    for (const char* cmd : {"run", "check"}) {
      const fs::path out = d / "B";
      const std::string args =
          std::string(cmd) + " --restart " + a.string() + " --set " + set + " --set run.strain=0.6";
      const Result r = shell(std::string(cmd) == "run" ? densus_cmd(args + " --out " + out.string())
                                                       : std::string(DENSUS_BINARY) + " " + args);
      EXPECT_EQ(r.status, 2) << cmd << " " << set << "\n" << r.output;
      EXPECT_NE(r.output.find(want), std::string::npos) << cmd << " " << set << "\n" << r.output;
      EXPECT_FALSE(fs::exists(out)) << "nothing written for a refused restart: " << set;
    }
  }
  // The message names the run file and what was asked: 100 in place of 300.
  const Result r = shell(densus_cmd("run --restart " + a.string() + " --out " + (d / "B").string() +
                                    " --set particles.count=100 --set run.strain=0.6"));
  EXPECT_NE(r.output.find("(300 in " + from + ", 100 asked): the particle set is the saved state's"), std::string::npos)
      << r.output;
  fs::remove_all(d);
}

// A strain or a step count the run has already passed would run no step: refused with both strains (or steps),
// also when a finished run is continued without a new run.strain.
TEST(RestartCli, AStrainAlreadyPassedIsRefused) {
  const fs::path d = scratch("passed");
  const fs::path a = first_leg(d, "0.3");
  const auto j = summary_of(a);
  const double at = j["strain"];
  ASSERT_GE(at, 0.3);
  char strain[32];
  std::snprintf(strain, sizeof strain, "%.6g", at);
  for (const std::string& set : {std::string(" --set run.strain=0.2"), std::string("")}) {
    const Result r = shell(densus_cmd("run --restart " + a.string() + " --out " + (d / "B").string() + set));
    EXPECT_EQ(r.status, 2) << set << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string("run.strain = ") + (set.empty() ? "0.3" : "0.2") +
                            " is already passed: " + (a / "run.h5").string() + " stands at strain " + strain),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(d / "B"));
  }
  const Result r =
      shell(densus_cmd("run --restart " + a.string() + " --out " + (d / "B").string() + " --set run.steps=10"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("run.steps = 10 is already passed: " + (a / "run.h5").string() + " stands at shear step " +
                          std::to_string(j["steps"].get<int64_t>())),
            std::string::npos)
      << r.output;
  fs::remove_all(d);
}

// A restart that changes the physics (here the rate, through shear.inertial_number 0.05 -> 0.1) says so in the
// log, the end summary and summary.json, gives the plates the new rate, and averages only after the restart strain;
// one that changes only run keys keeps the window of the scene. The continued run.h5 reaches the first leg's
// frames through /history/previous, also once both directories moved together.
TEST(RestartCli, ChangedPhysicsIsAnnouncedAndStartsANewWindow) {
  const fs::path d = scratch("physics");
  const fs::path a = first_leg(d, "0.3");
  const auto first = summary_of(a);
  const double at = first["strain"];
  const Result r = shell(std::string(DENSUS_BINARY) + " run --restart " + a.string() + " --out " + (d / "B").string() +
                         " --threads 1 --set shear.inertial_number=0.1 --set run.strain=0.6");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(
      r.output.find("restart: the physics changes here: shear.inertial_number 0.05 -> 0.1 (the plates' shear rate"),
      std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("continued from " + (a / "run.h5").string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the physics changed there: the averages start at strain"), std::string::npos) << r.output;
  const auto j = summary_of(d / "B");
  EXPECT_EQ(j["restart_from"], (a / "run.h5").string());
  EXPECT_EQ(j["restart_strain"].get<double>(), at);
  EXPECT_EQ(j["restart_changes"]["shear.inertial_number"], nlohmann::json::array({"0.05", "0.1"}));
  EXPECT_EQ(j["restart_changes"]["run.strain"], nlohmann::json::array({"0.3", "0.6"}));
  EXPECT_EQ(j["restart_physics_changes"], nlohmann::json::array({"shear.inertial_number"}));
  // The window: only the rows after the restart strain (the continued run.h5 holds both legs' observables).
  long after = 0, before = 0;
  for (double s : read<double>(d / "B" / "run.h5", "observables/strain/value")) {
    after += s > at;
    before += s >= 0.1 && s <= at;
  }
  EXPECT_GT(j["average_from_strain"].get<double>(), at);
  EXPECT_EQ(j["average_samples"].get<long>(), after);
  EXPECT_GT(before, 10) << "the first leg's rows of the scene's window are left out";
  // The plates run at the new rate: twice the nominal one, and the rate run over the window near twice the first's.
  EXPECT_DOUBLE_EQ(j["shear_rate"].get<double>(), 2 * first["shear_rate"].get<double>());
  EXPECT_GT(j["shear_rate_run"].get<double>(), 1.6 * first["shear_rate_run"].get<double>());
  // Only run keys changed: the scene's window, no physics change.
  const Result same = shell(
      densus_cmd("run --restart " + a.string() + " --out " + (d / "C").string() + " --threads 1 --set run.strain=0.6"));
  ASSERT_EQ(same.status, 0) << same.output;
  const auto k = summary_of(d / "C");
  long from_01 = 0;
  for (double s : read<double>(d / "C" / "run.h5", "observables/strain/value")) from_01 += s >= 0.1;
  EXPECT_EQ(k["average_from_strain"].get<double>(), 0.1);
  EXPECT_EQ(k["restart_physics_changes"], nlohmann::json::array());
  EXPECT_EQ(k["average_samples"].get<long>(), from_01);
  // /history: the restart point and the first leg's frames through the external link, after a move of both.
  EXPECT_EQ(history_attr(d / "B" / "run.h5", "previous_run"), "../A/run.h5");
  EXPECT_EQ(history_attr(d / "B" / "run.h5", "physics_changed"), "shear.inertial_number 0.05 -> 0.1");
  const auto legA = read<int64_t>(a / "run.h5", "particles/grains/position/step");
  ASSERT_FALSE(legA.empty());
  const fs::path moved = d.string() + "_moved";
  fs::remove_all(moved);
  fs::rename(d, moved);
  EXPECT_EQ(read<int64_t>(moved / "B" / "run.h5", "history/previous/particles/grains/position/step"), legA);
  const auto own = read<int64_t>(moved / "B" / "run.h5", "particles/grains/position/step");
  ASSERT_FALSE(own.empty());
  EXPECT_GT(own.front(), legA.back() - 1) << "the continued run's own frames start at the restart";
  fs::remove_all(moved);
}

// The case: fluid.viscous_number 0.1 -> 0.2 on a restart of a lubricated run is announced, and the new
// window holds no row of the first regime.
TEST(RestartCli, AChangedViscousNumberStartsTheWindowAtTheRestart) {
  const fs::path d = scratch("viscous");
  std::ofstream(d / "scene.toml") << lub_scene;
  Result r = shell(
      densus_cmd("run " + (d / "scene.toml").string() + " --out " + (d / "A").string() +
                 " --threads 1 --set fluid.viscous_number=0.1 --set run.strain=0.3 --set run.average_from_strain=0.1"));
  ASSERT_EQ(r.status, 0) << r.output;
  const double at = summary_of(d / "A")["strain"];
  r = shell(std::string(DENSUS_BINARY) + " run --restart " + (d / "A").string() + " --out " + (d / "B").string() +
            " --threads 1 --set fluid.viscous_number=0.2 --set run.strain=0.5");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("restart: the physics changes here: fluid.viscous_number 0.1 -> 0.2 (viscosity "),
            std::string::npos)
      << r.output;
  const auto j = summary_of(d / "B");
  EXPECT_EQ(j["restart_physics_changes"], nlohmann::json::array({"fluid.viscous_number"}));
  EXPECT_GT(j["average_from_strain"].get<double>(), at);
  EXPECT_EQ(j["Iv"].get<double>(), 0.2);
  fs::remove_all(d);
}

// What is wrong with a run that cannot be continued, said as such (exit 2, nothing written): run.h5 copied without
// its restart.h5, a restart.h5 without its run.h5, an HDF5 file that is not a densus run, a file that is not HDF5,
// a directory without a run.
TEST(RestartCli, MissingStateAndForeignFilesSayWhatIsWrong) {
  const fs::path d = scratch("foreign");
  const fs::path a = first_leg(d, "0.3");
  fs::create_directories(d / "copy");
  fs::copy_file(a / "run.h5", d / "copy" / "run.h5");
  fs::create_directories(d / "state");
  fs::copy_file(a / "restart.h5", d / "state" / "restart.h5");
  {
    const hid_t f = H5Fcreate((d / "other.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t g = H5Gcreate2(f, "/data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    H5Fclose(f);
  }
  std::ofstream(d / "text.h5") << "not HDF5\n";
  fs::create_directories(d / "empty");
  const auto frames = read<int64_t>(a / "run.h5", "particles/grains/position/step");
  const std::pair<fs::path, std::string> cases[] = {
      {d / "copy",
       (d / "copy" / "restart.h5").string() + " is missing: " + (d / "copy" / "run.h5").string() +
           " keeps its restart state there (its /restart links to it), and the run saved it (run.h5 holds " +
           std::to_string(frames.size()) + " particle frames, the last at step " + std::to_string(frames.back()) +
           "). Copy restart.h5 together with run.h5"},
      {d / "copy" / "run.h5", (d / "copy" / "restart.h5").string() + " is missing"},
      {d / "state" / "restart.h5",
       (d / "state" / "run.h5").string() + " is missing: a restart needs the run.h5 beside"},
      {d / "other.h5", (d / "other.h5").string() + " is not a densus run: it has no /parameters scene"},
      {d / "text.h5", (d / "text.h5").string() + " is not an HDF5 file"},
      {d / "empty", "the directory holds no run.h5 (not the output directory of a densus run)"},
      {d / "nothing", "no such file or directory"},
  };
  for (const auto& [from, want] : cases) {
    const Result r =
        shell(densus_cmd("run --restart " + from.string() + " --out " + (d / "B").string() + " --set run.strain=1"));
    EXPECT_EQ(r.status, 2) << from << "\n" << r.output;
    EXPECT_NE(r.output.find(want), std::string::npos) << from << "\n" << r.output;
    EXPECT_EQ(r.output.find("HDF5:"), std::string::npos) << "not an HDF5 call's words\n" << r.output;
    EXPECT_FALSE(fs::exists(d / "B")) << from;
  }
  fs::remove_all(d);
}

// The stopping rule after a restart that changed the physics reads only the new regime: its detected transient,
// and so its window, start after the restart strain, even for a change too small to show in mu (T_y 750 -> 760 Pa
// after a first leg steady from strain 0.2 or so: MSER-5 over both legs cut at strain 0.009, in the first one).
TEST(RestartCli, TheStoppingRuleReadsOnlyTheNewRegime) {
  const fs::path d = scratch("stop");
  const fs::path a = first_leg(d, "1.0");
  const double at = summary_of(a)["strain"];
  const Result r = shell(densus_cmd("run --restart " + a.string() + " --out " + (d / "B").string() +
                                    " --threads 1 --set shear.normal_stress=760 --set run.strain=30"
                                    " --set run.target_mu_err=0.01"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = summary_of(d / "B");
  EXPECT_EQ(j["stop_reason"], "target_mu_err");
  EXPECT_GT(j["window_strain"][0].get<double>(), at);
  EXPECT_GT(j["transient_strain"].get<double>(), at);
  EXPECT_EQ(j["average_from_strain"], j["window_strain"][0]);
  fs::remove_all(d);
}
