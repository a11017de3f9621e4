// Crash safety and exactness through the `densus` binary alone: a restart on another
// thread count continues bit-identically; an unwritable or full output directory is a clear error, and
// what was written before it stays readable. run.h5 is read with the HDF5 C API (no densus headers).
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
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
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\n";
// The full pair model on triangulation edges: Maxwell states and edges must carry over too.
const char* lub_scene =
    "[particles]\ncount = 200\nseed = 5\n[shear]\ninertial_number = 0.05\n[fluid]\nviscous_number = 0.2\n"
    "[lubrication]\npairs = \"triangulation\"\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\n";
// The same with the plates' speed reset to gammadot H at every step (shear.rate_control = "rate").
const char* rate_scene =
    "[particles]\ncount = 200\nseed = 5\n[shear]\ninertial_number = 0.05\nrate_control = \"rate\"\n"
    "[fluid]\nviscous_number = 0.2\n[lubrication]\npairs = \"triangulation\"\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 200\n[output]\nprogress = false\n";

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
