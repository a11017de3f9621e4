// One shear step of the dry reference cell (and of the lubricated one) at N = 1000, 8000 and 64000 on
// 1 and 2 threads, on the tiled reference packing of bench_scene.hpp. Counters: particle-steps per
// second, each system's share of the step (from the schedule's timers), the team's loops per step
// (kernels/team.hpp) and the 10th percentile and median of the steps' wall times. BM_DryStepTBB: the
// same step with the loops handed to TBB (kernels/grain.hpp, tbb_loops), for the A/B of the hand-off.
// DENSUS_TEAM_SPIN_US=us sets the team's spin window (team_spin_us, 200 us by default).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <vector>

#include "bench/bench_scene.hpp"
#include "kernels/grain.hpp"

using namespace densus;
using namespace densus::bench;

namespace {

// `scene` run on `threads`: 50 steps out of the timing (the first neighbour build and the start-up), then one
// step per iteration; `tbb`: every loop handed to TBB instead of the team (kernels/grain.hpp).
void run_scene(benchmark::State& state, const std::string& scene, int threads, bool tbb = false) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  struct Loops {  // the loops' hand-off for this benchmark only (kernels/grain.hpp)
    explicit Loops(bool t) { tbb_loops = t; }
    ~Loops() { tbb_loops = false; }
  } loops(tbb);
  if (const char* spin = std::getenv("DENSUS_TEAM_SPIN_US")) team_spin_us = std::atof(spin);  // the team's spin window
  Simulation sim(load_scene_text(scene, "bench.toml"), RunOptions{});
  sim.setup_particles();
  sim.begin_shear();
  for (int k = 0; k < 50; ++k) sim.step();
  const_cast<Schedule&>(sim.schedule()).reset_timers();
  const int64_t builds = sim.world().neighbour_builds;
  const uint64_t loops0 = team.loops();
  // Each step's wall time too: on a shared machine the 10th percentile is the figure the other jobs disturb least.
  std::vector<double> wall;
  wall.reserve(1 << 16);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    sim.step();
    if (wall.size() < wall.capacity())
      wall.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["team_loops_per_step"] = double(team.loops() - loops0) / double(state.iterations());
  std::sort(wall.begin(), wall.end());
  state.counters["p10_step_us"] = wall.empty() ? 0.0 : wall[wall.size() / 10];
  state.counters["median_step_us"] = wall.empty() ? 0.0 : wall[wall.size() / 2];
  const double N = double(sim.world().p.size());
  state.counters["N"] = N;
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(N * double(state.iterations()), benchmark::Counter::kIsRate);
  // steps per neighbour rebuild over the timed steps (the rebuild criterion at work)
  state.counters["steps_per_build"] =
      double(state.iterations()) / double(std::max<int64_t>(1, sim.world().neighbour_builds - builds));
  double total = 0;
  for (const auto& s : sim.schedule().systems()) total += s.seconds;
  for (const auto& s : sim.schedule().systems()) state.counters["share_" + s.name] = s.seconds / total;
}

void run_steps(benchmark::State& state, double inertial_number, const std::string& extra, bool morton = false,
               bool tbb = false) {
  run_scene(state, tiled_scene(int(state.range(0)), inertial_number, extra, morton), int(state.range(1)), tbb);
}

void BM_DryStep(benchmark::State& state) { run_steps(state, 0.005, ""); }
// the same with every loop handed to TBB (parallel_for, parallel_deterministic_reduce) instead of the team
void BM_DryStepTBB(benchmark::State& state) { run_steps(state, 0.005, "", false, true); }
// the same packing stored along a Morton curve (kernels/reorder.hpp)
void BM_DryStepMorton(benchmark::State& state) { run_steps(state, 0.005, "", true); }
// the tiled packing shuffled at random (a prepared packing's creation order), reordered at the rebuilds
void BM_DryStepShuffled(benchmark::State& state) {
  const int n = int(state.range(0));
  run_scene(state, tiled_scene(n, n, n, 0.005, "", Order::shuffled), int(state.range(1)));
}
// N = 100 000: 5 x 4 x 5 tiles (4 along the plates' normal), in tile order with the reorder at rebuilds
// (range(0) = 0), shuffled (1), in tile order without reorder (2) or shuffled with the Hilbert reorder (3)
void BM_DryStep100k(benchmark::State& state) {
  const int v = int(state.range(0));
  if (v == 3) space_curve = SpaceCurve::hilbert;
  run_scene(state,
            tiled_scene(5, 4, 5, 0.005, v == 2 ? "[neighbours]\nreorder = false\n" : "",
                        v == 1 || v == 3 ? Order::shuffled : Order::tiles),
            int(state.range(1)));
  space_curve = SpaceCurve::morton;
}
// the reorder along a Hilbert curve instead of the Morton one (kernels/reorder.hpp space_curve), from the
// tile order (range(0) = tiles per axis) or shuffled (range(0) = -tiles per axis)
void BM_DryStepHilbert(benchmark::State& state) {
  const int n = std::abs(int(state.range(0)));
  space_curve = SpaceCurve::hilbert;
  run_scene(state, tiled_scene(n, n, n, 0.005, "", state.range(0) < 0 ? Order::shuffled : Order::tiles),
            int(state.range(1)));
  space_curve = SpaceCurve::morton;
}
// the particles kept in the order they were loaded (tile order): neighbours.reorder = false
void BM_DryStepNoReorder(benchmark::State& state) { run_steps(state, 0.005, "[neighbours]\nreorder = false\n"); }
void BM_LubStep(benchmark::State& state) {
  run_steps(state, 0.14, "[fluid]\nviscous_number = 0.21\n[lubrication]\npairs = \"triangulation\"\n");
}
void BM_LubExplicitStep(benchmark::State& state) {  // the explicit limiting-factor scheme, same dt
  run_steps(state, 0.14,
            "[fluid]\nviscous_number = 0.21\n[lubrication]\npairs = \"triangulation\"\nintegration = \"explicit\"\n"
            "step_factor = 10.0\n");
}
void BM_LubCutoffStep(benchmark::State& state) {
  run_steps(state, 0.14, "[fluid]\nviscous_number = 0.21\n[lubrication]\npairs = \"cutoff\"\n");
}

}  // namespace

// tiles per axis (1, 2, 4 -> N = 1000, 8000, 64000) and threads
BENCHMARK(BM_DryStep)->ArgsProduct({{1, 2, 4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStepTBB)->ArgsProduct({{1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStepNoReorder)->ArgsProduct({{1, 2, 4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStepShuffled)->ArgsProduct({{1, 2, 4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStepHilbert)->ArgsProduct({{1, 4, -4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStep100k)->ArgsProduct({{0, 1, 2, 3}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_DryStepMorton)->ArgsProduct({{4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_LubStep)->ArgsProduct({{1, 2, 4}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_LubExplicitStep)->ArgsProduct({{1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_LubCutoffStep)->ArgsProduct({{1, 2}, {1, 2}})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
