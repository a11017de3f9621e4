// The loop users run: `densus run --restart PACK --out DIR --set run.steps=S [--threads T]` as one benchmark
// iteration, in process (Simulation::run: the schedule with plates, guards, observables and snapshots at
// the scene's intervals, the run file, the summary, run.xdmf). The packing is the reference scene confined
// once (prepared by its own preparation, not tiled) and kept in the temporary directory between benchmark
// processes (densus_bench_run_<scene>_<N>/: delete it to prepare again). Counters: particle-steps per second
// of the whole iteration (the figure a user's stopwatch gives) and of the shear loop alone (summary.json's
// particle_steps_per_second, which `densus run` prints), the threads the run used and its per-system shares.
//   BM_Run/<scene>/<N>/<threads>: scene 0 dry (scenes/shear_dry.toml), 1 lubricated (shear_lub.toml),
//   2 coupled (shear_pfv.toml); threads 0 is the run's own measured choice (ecs/thread_trial.hpp).
#include <benchmark/benchmark.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/simulation.hpp"

using namespace densus;
namespace fs = std::filesystem;

namespace {

const char* scene_name(int s) { return s == 0 ? "shear_dry" : (s == 1 ? "shear_lub" : "shear_pfv"); }

// The confined packing of `scene` with N spheres: its run.h5 (the first shear frame, the restart state).
std::string packing(int scene, int n) {
  const fs::path dir = fs::temp_directory_path() / ("densus_bench_run_" + std::string(scene_name(scene)) + "_" +
                                                    std::to_string(n));
  const fs::path h5 = dir / "run.h5";
  if (fs::exists(h5) && fs::exists(dir / "restart.h5")) return h5.string();
  fs::remove_all(dir);
  Scene s = load_scene_file(std::string(DENSUS_SOURCE_DIR) + "/scenes/" + scene_name(scene) + ".toml");
  s.set("particles.count=" + std::to_string(n));
  s.set("run.steps=1");
  RunOptions opt;
  opt.out_dir = dir.string();
  opt.quiet = true;
  Simulation sim(s, opt);
  sim.run();
  return h5.string();
}

void BM_Run(benchmark::State& state) {
  const int scene = int(state.range(0)), n = int(state.range(1)), threads = int(state.range(2));
  const std::string pack = packing(scene, n);
  // Steps: about 3e7 particle-steps dry, fewer where a step costs more.
  const long steps = scene == 0 ? 30000000L / n : (scene == 1 ? 2000000L / n : 1000000L / n);
  const fs::path out = fs::temp_directory_path() / ("densus_bench_run_out_" + std::to_string(::getpid()));
  nlohmann::json summary;
  double loop_rate = 0;
  for (auto _ : state) {
    fs::remove_all(out);
    Scene s = load_scene_text(read_scene_toml(pack), pack + ":/parameters/scene");
    s.set("run.steps=" + std::to_string(steps + 1));  // the restart is at shear step 1
    RunOptions opt;
    opt.out_dir = out.string();
    opt.restart = pack;
    opt.threads = threads;
    opt.quiet = true;
    opt.catch_signals = false;
    Simulation sim(s, opt);
    sim.run();
    std::ifstream in(out / "summary.json");
    summary = nlohmann::json::parse(in);
    loop_rate = summary.value("particle_steps_per_second", 0.0);
  }
  state.counters["N"] = n;
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(double(n) * double(steps) * double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["loop_particle_steps_per_s"] = loop_rate;
  state.counters["threads_used"] = summary.value("threads", 0);
  for (const auto& [k, v] : summary.items())
    if (k.rfind("share_", 0) == 0 && v.is_number() && v.get<double>() >= 0.01) state.counters[k] = v.get<double>();
  fs::remove_all(out);
}

}  // namespace

BENCHMARK(BM_Run)
    ->ArgsProduct({{0}, {1000, 8000}, {0, 1, 2}})
    ->ArgsProduct({{1, 2}, {1000}, {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true)
    ->UseRealTime();
