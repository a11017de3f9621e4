// `densus run` as a user drives it, through the binary: a run already in --out is never replaced unasked
// (a second run and a restart into the same directory are refused, --overwrite replaces); Ctrl-C (a real
// SIGINT to the child process) stops the run cleanly with everything saved, and the saved state continues
// bit for bit; a second signal ends it at once.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <tbb/info.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <thread>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "ecs/simulation.hpp"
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

// Raw 8-byte words (doubles or int64) of a dataset, with its dims.
template <class T>
std::vector<T> read_all(const fs::path& file, const std::string& path, std::vector<hsize_t>* dims = nullptr) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  std::vector<T> out;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return out;
  const hid_t d = H5Dopen2(f, path.c_str(), H5P_DEFAULT);
  if (d >= 0) {
    const hid_t s = H5Dget_space(d);
    std::vector<hsize_t> ext(std::max(H5Sget_simple_extent_ndims(s), 0));
    H5Sget_simple_extent_dims(s, ext.data(), nullptr);
    out.resize(std::size_t(H5Sget_simple_extent_npoints(s)));
    const hid_t type = std::is_same_v<T, double> ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
    if (!out.empty() && H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) out.clear();
    if (dims) *dims = ext;
    H5Sclose(s);
    H5Dclose(d);
  }
  H5Fclose(f);
  return out;
}

int64_t restart_step(const fs::path& dir) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  int64_t step = -1;
  const hid_t f = H5Fopen((dir / "restart.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return step;
  const hid_t a = H5Aopen_by_name(f, "/restart", "step", H5P_DEFAULT, H5P_DEFAULT);
  if (a >= 0) {
    H5Aread(a, H5T_NATIVE_INT64, &step);
    H5Aclose(a);
  }
  H5Fclose(f);
  return step;
}

// `densus ARGS` as a child process whose stderr the test reads: started, then signalled once its stderr
// shows `ready` (e.g. the end of the preparation), then waited for.
struct Child {
  pid_t pid = -1;
  int err = -1;  // read end of the child's stderr
  std::string output;

  explicit Child(const std::vector<std::string>& args) {
    int fd[2];
    if (pipe(fd) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fd[1], 2);
      dup2(fd[1], 1);
      close(fd[0]);
      close(fd[1]);
      std::vector<char*> argv{const_cast<char*>(DENSUS_BINARY)};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(DENSUS_BINARY, argv.data());
      _exit(127);
    }
    close(fd[1]);
    err = fd[0];
  }
  // Reads stderr until it holds `text` (false at end of file).
  bool wait_for(const std::string& text) {
    char buf[4096];
    while (output.find(text) == std::string::npos) {
      const ssize_t n = read(err, buf, sizeof buf);
      if (n <= 0) return false;
      output.append(buf, std::size_t(n));
    }
    return true;
  }
  // SIGINT `after` its stderr shows `ready`; true when it then exited with 130 (128 + SIGINT), as a shell says.
  // The wait status and the whole output are kept for the messages.
  bool interrupted_after(const std::string& ready, std::chrono::milliseconds after) {
    if (pid <= 0 || !wait_for(ready)) return false;
    std::this_thread::sleep_for(after);
    if (kill(pid, SIGINT) != 0) return false;
    status = wait();
    return WIFEXITED(status) && WEXITSTATUS(status) == 130;
  }
  int status = 0;
  int wait() {  // the wait status; the rest of the output is read first
    char buf[4096];
    for (ssize_t n; (n = read(err, buf, sizeof buf)) > 0;) output.append(buf, std::size_t(n));
    close(err);
    int st = 0;
    waitpid(pid, &st, 0);
    return st;
  }
};

const char* dry_scene =
    "[particles]\ncount = 300\nseed = 11\n[shear]\ninertial_number = 0.05\n"
    "[run]\nobserve_interval = 50\nsnapshot_interval = 100\n[output]\nprogress = false\nenergy_budget = true\n";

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
  {  // the earlier leg it replaced is not linked as /history/previous (that would be this very file)
    const hid_t f = H5Fopen((a / "run.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_GT(H5Lexists(f, "/history", H5P_DEFAULT), 0);
    EXPECT_EQ(H5Lexists(f, "/history/previous", H5P_DEFAULT), 0);
    H5Fclose(f);
  }
  fs::remove_all(d);
}

// Ctrl-C during the shear: the run stops at the next step with status "interrupted", exit code 130, its
// state, last frame, run.xdmf and summary.json written, and one line saying how to continue; continued as
// that line says, it gives the uninterrupted run's frames and observables bit for bit.
TEST(RunCli, SigintStopsCleanlyAndTheStateContinuesExactly) {
  const fs::path d = scratch("sigint");
  std::ofstream(d / "scene.toml") << dry_scene;
  const fs::path a = d / "A";
  Child run({"run", (d / "scene.toml").string(), "--out", a.string(), "--threads", "2", "--set", "run.steps=100000000"});
  // 300 ms after the preparation: shearing by now
  ASSERT_TRUE(run.interrupted_after("prepared in", std::chrono::milliseconds(300)))
      << "wait status " << run.status << "\n" << run.output;

  const auto j = summary(a);
  EXPECT_EQ(j["status"], "interrupted");
  const int64_t step = j["steps"];
  EXPECT_GT(step, 0);
  EXPECT_EQ(j["error"].get<std::string>().rfind("interrupted by SIGINT at shear step " + std::to_string(step), 0), 0u)
      << j["error"];
  EXPECT_EQ(restart_step(a), step) << "the state of the step it stopped at";
  const auto frames = read_all<int64_t>(a / "run.h5", "particles/grains/position/step");
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames.back(), step) << "a last particle frame";
  EXPECT_TRUE(fs::exists(a / "run.xdmf") && fs::exists(a / "run.xdmf.h5"));
  const std::string again = "Continue with: densus run --restart " + a.string() + " --out " + a.string() + "-2";
  EXPECT_NE(run.output.find(again), std::string::npos) << run.output;

  // Continued as the line says, to `step + 300`; against one uninterrupted run to the same step.
  const std::string to = "run.steps=" + std::to_string(step + 300);
  Result r = shell(densus_cmd("run --restart " + quoted(a.string()) + " --out " + quoted(a.string() + "-2") +
                              " --threads 2 --quiet --set " + to));
  ASSERT_EQ(r.status, 0) << r.output;
  r = shell(densus_cmd("run " + quoted((d / "scene.toml").string()) + " --out " + quoted((d / "ref").string()) +
                       " --threads 2 --quiet --set " + to));
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path b = a.string() + "-2", ref = d / "ref";
  EXPECT_EQ(summary(b)["status"], "ok");
  const auto steps_ref = read_all<int64_t>(ref / "run.h5", "particles/grains/position/step");
  const auto steps_b = read_all<int64_t>(b / "run.h5", "particles/grains/position/step");
  ASSERT_FALSE(steps_b.empty());
  EXPECT_EQ(steps_b.back(), step + 300);
  for (const char* field : {"position", "velocity", "angular_velocity", "force"}) {
    const std::string p = std::string("particles/grains/") + field + "/value";
    const auto x = read_all<double>(ref / "run.h5", p), y = read_all<double>(b / "run.h5", p);
    const std::size_t frame = x.size() / steps_ref.size();
    for (std::size_t k = 0; k < steps_b.size(); ++k) {
      const auto it = std::find(steps_ref.begin(), steps_ref.end(), steps_b[k]);
      if (it == steps_ref.end()) continue;  // the interrupted step's own frame: not a snapshot step
      const std::size_t kr = std::size_t(it - steps_ref.begin());
      EXPECT_EQ(std::memcmp(&x[kr * frame], &y[k * frame], frame * sizeof(double)), 0)
          << field << " differs at step " << steps_b[k];
    }
  }
  EXPECT_EQ(steps_ref.back(), steps_b.back());
  for (const char* obs : {"mu", "phi", "kinetic_energy", "work_plates", "energy_residual"}) {
    const std::string p = std::string("observables/") + obs;
    EXPECT_EQ(read_all<int64_t>(ref / "run.h5", p + "/step"), read_all<int64_t>(b / "run.h5", p + "/step")) << obs;
    const auto x = read_all<double>(ref / "run.h5", p + "/value"), y = read_all<double>(b / "run.h5", p + "/value");
    ASSERT_EQ(x.size(), y.size()) << obs;
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(double)), 0) << obs;
  }
  fs::remove_all(d);
}

// SIGTERM (a batch system's kill) during the preparation: stopped there (exit 143), the preparation's state
// saved, no frame yet; continued, the run equals the uninterrupted one. A second SIGTERM right after the
// first ends the process at once.
TEST(RunCli, SigtermInThePreparationAndASecondSignal) {
  const fs::path d = scratch("sigterm");
  std::ofstream(d / "scene.toml") << dry_scene;
  const fs::path a = d / "A";
  {
    Child run({"run", (d / "scene.toml").string(), "--out", a.string(), "--set", "run.steps=200"});
    ASSERT_TRUE(run.wait_for("preparing")) << run.output;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_EQ(kill(run.pid, SIGTERM), 0);
    const int st = run.wait();
    ASSERT_TRUE(WIFEXITED(st)) << run.output;
    if (run.output.find("prepared in") != std::string::npos) GTEST_SKIP() << "the preparation ended first";
    EXPECT_EQ(WEXITSTATUS(st), 143) << run.output;
    EXPECT_NE(run.output.find("interrupted by SIGTERM at preparation step"), std::string::npos) << run.output;
  }
  EXPECT_EQ(summary(a)["status"], "interrupted");
  EXPECT_GT(restart_step(a), 0);
  EXPECT_TRUE(read_all<int64_t>(a / "run.h5", "particles/grains/position/step").empty()) << "no frame before the shear";
  Result r = shell(densus_cmd("run --restart " + quoted(a.string()) + " --out " + quoted(a.string() + "-2") +
                              " --quiet"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = shell(densus_cmd("run " + quoted((d / "scene.toml").string()) + " --out " + quoted((d / "ref").string()) +
                       " --quiet --set run.steps=200"));
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path b = a.string() + "-2";
  EXPECT_EQ(summary(b)["steps"], summary(d / "ref")["steps"]);
  EXPECT_EQ(summary(b)["prepare_steps"], summary(d / "ref")["prepare_steps"]);
  EXPECT_EQ(read_all<double>(b / "run.h5", "particles/grains/position/value"),
            read_all<double>(d / "ref" / "run.h5", "particles/grains/position/value"));

  // Two signals back to back (two kinds: two of one kind pending at once would merge into one): the second
  // ends the process by its default action, without waiting for the step to end.
  Child twice({"run", (d / "scene.toml").string(), "--out", (d / "C").string(), "--set", "run.steps=100000000"});
  ASSERT_TRUE(twice.wait_for("prepared in")) << twice.output;
  kill(twice.pid, SIGINT);
  kill(twice.pid, SIGTERM);
  const int st = twice.wait();
  // (Two threads may take them in either order: whichever comes second ends the process.)
  EXPECT_TRUE(WIFSIGNALED(st) && (WTERMSIG(st) == SIGTERM || WTERMSIG(st) == SIGINT))
      << (WIFEXITED(st) ? "exit " + std::to_string(WEXITSTATUS(st)) : "signal " + std::to_string(WTERMSIG(st)))
      << "\n" << twice.output;
  fs::remove_all(d);
}

// Ctrl-C while a large packing is placed (10^6 spheres take minutes): the placement stops at once, exit 130,
// summary.json says the run was interrupted while the packing was placed, no run.h5 is left behind, and the
// line said names that there is nothing to continue from.
TEST(RunCli, SigintStopsThePlacementOfALargePacking) {
  const fs::path d = scratch("sigint_setup");
  std::ofstream(d / "scene.toml") << "[particles]\ncount = 1000000\nseed = 3\n";
  const fs::path a = d / "A";
  Child run({"run", (d / "scene.toml").string(), "--out", a.string()});
  // 1.5 s after the first line (what it will do): placing by now (about 270 s in all)
  ASSERT_TRUE(run.interrupted_after("1000000 spheres", std::chrono::milliseconds(1500)))
      << "wait status " << run.status << "\n" << run.output;
  const auto j = summary(a);
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["error"], "interrupted by SIGINT while the packing was placed") << j["error"];
  EXPECT_FALSE(fs::exists(a / "run.h5"));
  EXPECT_NE(run.output.find("nothing was saved to continue from"), std::string::npos) << run.output;
  fs::remove_all(d);
}

// The wall-clock rule for restart states between snapshots: a tenth of the elapsed time, at least half a
// second, at least 20 times the last write's cost.
TEST(RunCli, RestartStateIsDueAfterATenthOfTheElapsedTime) {
  using densus::restart_state_due;
  EXPECT_FALSE(restart_state_due(0.4, 1.0, 0.0));    // the half-second floor
  EXPECT_TRUE(restart_state_due(0.5, 1.0, 0.0));
  EXPECT_FALSE(restart_state_due(9.9, 100.0, 0.0));  // a tenth of 100 s
  EXPECT_TRUE(restart_state_due(10.0, 100.0, 0.0));
  EXPECT_FALSE(restart_state_due(5.0, 10.0, 0.3));   // a 0.3 s write: not more often than every 6 s
  EXPECT_TRUE(restart_state_due(6.0, 10.0, 0.3));
}

// --threads 0 is all cores, as run.threads = 0; more threads than cores run, with a warning (said and in
// summary.json).
TEST(RunCli, ThreadsZeroIsAllCoresAndTooManyAreWarnedOf) {
  const fs::path d = scratch("threads");
  std::ofstream(d / "scene.toml") << dry_scene;
  const std::string scene = quoted((d / "scene.toml").string());
  const int cores = tbb::info::default_concurrency();
  Result r = shell(densus_cmd("run " + scene + " --out " + quoted((d / "all").string()) +
                              " --threads 0 --set run.steps=50 --set run.threads=1"));
  ASSERT_EQ(r.status, 0) << r.output;
  // --threads 0 overrides run.threads = 1: the run measures its thread count (ecs/thread_trial.hpp)
  EXPECT_EQ(summary(d / "all")["threads_mode"], cores > 1 ? "measured" : "fixed");
  EXPECT_EQ(r.output.find("threads on"), std::string::npos) << r.output;
  const int many = cores + 1;
  r = shell(densus_cmd("run " + scene + " --out " + quoted((d / "many").string()) + " --threads " +
                       std::to_string(many) + " --set run.steps=50"));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string warning =
      std::to_string(many) + " threads on " + std::to_string(cores) + " cores: the extra threads only share them";
  EXPECT_NE(r.output.find("warning: " + warning), std::string::npos) << r.output;
  const auto j = summary(d / "many");
  EXPECT_EQ(j["threads"], many);
  ASSERT_FALSE(j["warnings"].empty());
  EXPECT_EQ(j["warnings"][0].get<std::string>().rfind(warning, 0), 0u) << j["warnings"];
  fs::remove_all(d);
}

// The end of `densus run`: a few lines with the numbers of summary.json (mu, phi_bulk and their errors, I and
// I_run), not the whole record.
TEST(RunCli, EndsWithAShortSummaryOfSummaryJson) {
  const fs::path d = scratch("summary");
  std::ofstream(d / "scene.toml") << dry_scene;
  const Result r = shell(densus_cmd("run " + quoted((d / "scene.toml").string()) + " --out " +
                                    quoted((d / "A").string()) + " --set run.strain=2.5 --set run.average_from_strain=1"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = summary(d / "A");
  auto printed = [&](const std::string& label) {  // the number after "label = "
    const auto at = r.output.find(label + " = ");
    EXPECT_NE(at, std::string::npos) << label << "\n" << r.output;
    return at == std::string::npos ? -1.0 : std::stod(r.output.substr(at + label.size() + 3));
  };
  auto err_of = [&](const std::string& label) {  // the number after "label = X +- "
    const auto at = r.output.find(" +- ", r.output.find(label + " = "));
    return at == std::string::npos ? -1.0 : std::stod(r.output.substr(at + 4));
  };
  ASSERT_TRUE(j["mu"].is_number()) << j.dump();
  EXPECT_NEAR(printed("mu"), j["mu"].get<double>(), 1e-4 * std::abs(j["mu"].get<double>()));
  EXPECT_NEAR(err_of("mu"), j["mu_err"].get<double>(), 0.06 * j["mu_err"].get<double>());  // two digits
  EXPECT_NEAR(printed("phi_bulk"), j["phi_bulk"].get<double>(), 1e-4);
  EXPECT_NEAR(printed("I_run"), j["I_run"].get<double>(), 1e-4 * j["I_run"].get<double>());
  EXPECT_NE(r.output.find("strain 2.5 in " + std::to_string(j["steps"].get<int64_t>()) + " shear steps"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("the whole record: " + (d / "A").string() + "/summary.json"), std::string::npos);
  EXPECT_EQ(r.output.find("\"mu\":"), std::string::npos) << "not the JSON itself";
  fs::remove_all(d);
}

// A run whose averaging window is still in the start-up transient says so: summary.json (steady = false, the
// reason with mu's trend against its error), the log and the short end summary. The case of the sweep that
// reported mu = 3.7 at Iv = 0.45 (law 2.13) with mu falling through the whole window: N = 200 to strain 1.5,
// averaged from 0.5 (measured: mu 3.86, trend -3.5 per unit strain, 5.9 times its error).
TEST(RunCli, AWindowInTheTransientIsCalledNotSteady) {
  const fs::path d = scratch("transient");
  const Result r =
      shell(densus_cmd("run " + quoted(std::string(DENSUS_SOURCE_DIR) + "/scenes/shear_lub.toml") + " --out " +
                       quoted((d / "A").string()) +
                       " --threads 1 --set particles.count=200 --set fluid.viscous_number=0.45"
                       " --set run.strain=1.5 --set run.average_from_strain=0.5 --set run.observe_interval=40"
                       " --set run.guard_overlap=0.5 --set output.progress=false"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = summary(d / "A");
  EXPECT_EQ(j["status"], "ok");
  ASSERT_EQ(j["steady"], false) << j.dump(1);
  EXPECT_GT(j["average_samples"].get<int>(), 50);  // enough for MSER-5: it is the drift that fails
  EXPECT_EQ(j["mu_window_mser5"], false);
  const double trend = j["mu_trend"], err = j["mu_trend_err"], limit = j["mu_trend_limit"];
  EXPECT_LT(trend, 0.0);  // mu still falls
  EXPECT_GT(-trend, limit * err);
  const std::string why = j["steady_reason"];
  EXPECT_NE(why.find("MSER-5 finds no steady state in the window"), std::string::npos) << why;
  EXPECT_NE(why.find("mu drifts over the window"), std::string::npos) << why;
  EXPECT_NE(r.output.find("warning: the averages are not steady-state values: " + why), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("  NOT STEADY: " + why), std::string::npos) << r.output;
  fs::remove_all(d);
}

// run.strain at or before run.average_from_strain leaves the window empty: refused by `densus check` (and run),
// naming both keys and where each was set.
TEST(RunCli, StrainBeforeTheAveragingWindowIsRefused) {
  const fs::path d = scratch("window");
  std::ofstream(d / "scene.toml") << dry_scene;
  const std::string scene = quoted((d / "scene.toml").string());
  for (const char* cmd : {"check ", "run "}) {
    const Result r = shell(densus_cmd(std::string(cmd) + scene + " --set run.strain=1.5" +
                                      (std::string(cmd) == "run " ? " --out " + quoted((d / "A").string()) : "")));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--set: key 'run.strain': run.strain = 1.5 does not pass run.average_from_strain = 2 "
                            "(its default)"),
              std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(fs::exists(d / "A" / "summary.json")) << "refused before anything is written";
  fs::remove_all(d);
}
