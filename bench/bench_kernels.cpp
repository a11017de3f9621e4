// Per-kernel costs on the tiled reference packing (bench_scene.hpp) at N = 1000, 8000, 64000 on 1
// and 2 threads, each kernel called on the state of a sheared packing (50 steps after the start of
// the shear) exactly as the step calls it. Counters: wall-time ns per pair or per particle (the
// figure that adds up to the step; on 2 threads, per item of the whole loop) and the bytes each call
// moves at least (every array it reads or writes, counted once: to hold against the bandwidth).
// BM_*Morton: the same packing stored along a Morton curve (kernels/reorder.hpp), for the effect of
// the particle order on the pair loops at N = 64000.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <atomic>
#include <chrono>
#include <map>
#include <thread>
#include <memory>

#include "bench/bench_scene.hpp"
#include "ecs/neighbour_rebuild.hpp"
#include "kernels/cell_list.hpp"
#include "kernels/contact.hpp"
#include "kernels/grain.hpp"
#include "kernels/integrate.hpp"
#include "kernels/stress.hpp"
#include "kernels/walls.hpp"

using namespace densus;
using namespace densus::bench;

namespace {

// One sheared packing per size and order, built once and shared by the benchmarks.
Simulation& sheared(int n, bool morton) {
  static std::map<std::pair<int, bool>, std::unique_ptr<Simulation>> cache;
  auto& s = cache[{n, morton}];
  if (!s) {
    s = std::make_unique<Simulation>(load_scene_text(tiled_scene(n, 0.005, "", morton), "bench.toml"), RunOptions{});
    s->setup_particles();
    s->begin_shear();
    for (int k = 0; k < 50; ++k) s->step();
  }
  return *s;
}

ContactParams contact_params(const World& w) {
  ContactParams c;  // the defaults are the reference scene's contact law
  c.dt = w.dt;
  return c;
}

// Per item (pair or particle) time and bytes per call.
void report(benchmark::State& state, double items, const char* per, double bytes) {
  state.counters["items"] = items;
  state.counters[std::string("ns_per_") + per] =
      benchmark::Counter(items * double(state.iterations()) * 1e-9, benchmark::Counter::kIsRate |
                                                                        benchmark::Counter::kInvert);
  state.counters["bytes_per_call"] = bytes;
  state.counters["bytes_per_s"] = benchmark::Counter(bytes * double(state.iterations()), benchmark::Counter::kIsRate);
}

struct Threads {
  tbb::global_control limit;
  explicit Threads(const benchmark::State& s)
      : limit(tbb::global_control::max_allowed_parallelism, std::size_t(s.range(1))) {}
};

double contacts(const Pairs& q) {
  double c = 0;
  for (uint8_t v : q.contact) c += v;
  return c;
}

void contact_bench(benchmark::State& state, bool morton) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), morton).world();
  const ContactParams par = contact_params(w);
  for (auto _ : state)
    contact_forces(w.box, par, w.p.pos, w.p.vel, w.p.omega, w.p.radius, w.p.body, contact_spans(w.pairs));
  const double P = double(w.pairs.size()), C = contacts(w.pairs);
  // every pair: i, j, contact flag, two positions, radii, bodies read; branch, gap and slip work written;
  // pairs in contact also: two velocities and spins, spring and last branch read (the last normal is
  // rebuilt from it), spring written with the force and both torques
  report(state, P, "pair", P * (8 + 1 + 48 + 16 + 2 + 24 + 8 + 8) + C * (96 + 48 + 4 * 24 + 1));
  state.counters["contacts_per_pair"] = C / P;
}
void BM_Contact(benchmark::State& state) { contact_bench(state, false); }
void BM_ContactMorton(benchmark::State& state) { contact_bench(state, true); }

void BM_Walls(benchmark::State& state) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), false).world();
  const ContactParams par = contact_params(w);
  for (auto _ : state) wall_forces(par, w.plates, w.p.pos, w.p.vel, w.p.omega, w.p.radius, w.p.body, w.walls);
  const double N = double(w.p.size());
  // every sphere: position, radius, body read; per plate its gap (read and written) and slip work read;
  // a sphere whose gap is under eps also: spring and force read, spring, force, torque and slip written
  double near = 0;
  for (int s = 0; s < 2; ++s)
    for (std::size_t k = 0; k < w.p.size(); ++k) near += w.walls.gap[s][k] < par.roughness * w.p.radius[k];
  report(state, N, "particle", N * (24 + 8 + 1 + 2 * (8 + 8)) + near * (48 + 3 * 24 + 8));
}

void gather_bench(benchmark::State& state, bool morton) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), morton).world();
  const Pairs& q = w.pairs;
  const PairForceTerm terms[] = {{q.f_contact, q.t_contact_i, q.t_contact_j}};
  for (auto _ : state) gather_forces(q.i, w.index, terms, w.walls, w.p.force, w.p.torque);
  const double N = double(w.p.size()), E = double(w.index.entries.size());
  // offsets, plate forces and torques read, force and torque written; per CSR entry: the entry, the
  // pair's i, its force and one torque
  report(state, N, "particle", N * (4 + 4 * 24 + 2 * 24) + E * (4 + 4 + 24 + 24));
}
void BM_Gather(benchmark::State& state) { gather_bench(state, false); }
void BM_GatherMorton(benchmark::State& state) { gather_bench(state, true); }

// The leapfrog, dividing by m and I (as the step does) or with stored inverses (integrate_inverse: a
// product instead of two divisions per particle; measured, not wired: bench/RESULTS.md).
void integrate_bench(benchmark::State& state, bool inverse) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), false).world();
  // on copies: the shared state stays where the other benchmarks expect it
  std::vector<Vec3> pos = w.p.pos, vel = w.p.vel, omega = w.p.omega;
  std::vector<double> inv_m(w.p.size()), inv_i(w.p.size());
  for (std::size_t k = 0; k < w.p.size(); ++k) {
    inv_m[k] = 1 / w.p.mass[k];
    inv_i[k] = 1 / w.p.inertia[k];
  }
  IntegrateParams ip;
  ip.dt = w.dt;
  ip.plate_vel[0] = w.plates[0].vel;
  ip.plate_vel[1] = w.plates[1].vel;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        inverse ? integrate_inverse(w.box, ip, pos, vel, omega, w.p.force, w.p.torque, inv_m, inv_i, w.p.body)
                : integrate(w.box, ip, pos, vel, omega, w.p.force, w.p.torque, w.p.mass, w.p.inertia, w.p.body));
  const double N = double(w.p.size());
  report(state, N, "particle", N * (3 * 24 * 2 + 2 * 24 + 2 * 8 + 1));
}
void BM_Integrate(benchmark::State& state) { integrate_bench(state, false); }
void BM_IntegrateInverse(benchmark::State& state) { integrate_bench(state, true); }

void BM_Neighbours(benchmark::State& state) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), false).world();
  double rmean = 0;
  for (double r : w.p.radius) rmean += r;
  rmean /= double(w.p.size());
  std::size_t pairs = 0;
  for (auto _ : state) pairs = find_pairs(w.box, w.p.pos, w.p.radius, 1.0175, 0.3 * rmean).i.size();
  const double N = double(w.p.size());
  report(state, N, "particle", N * (24 + 8 + 4 + 4) + double(pairs) * 8);
  state.counters["pairs_per_particle"] = double(pairs) / N;
}

// A whole rebuild as the step makes it (ecs/neighbour_rebuild.cpp): the reorder of every component and the
// pair table's remap, the pair search, the carry-over of the per-pair state and the CSR index, on a copy
// of the sheared state made outside the timing.
void BM_NeighbourRebuild(benchmark::State& state) {
  Threads t(state);
  Simulation& sim = sheared(int(state.range(0)), false);
  const World& base = sim.world();
  RunRecord rec;
  for (auto _ : state) {
    state.PauseTiming();
    World w = base;
    state.ResumeTiming();
    rebuild_neighbours(sim.settings(), NeighbourView(w), rec);
    benchmark::DoNotOptimize(w.pairs.i.data());
  }
  report(state, double(base.p.size()), "particle", 0);
  state.counters["pairs_per_particle"] = double(base.pairs.size()) / double(base.p.size());
}

void BM_Stress(benchmark::State& state) {
  Threads t(state);
  World& w = sheared(int(state.range(0)), false).world();
  for (auto _ : state) {
    Mat3 s = pair_virial(w.pairs.f_contact, w.pairs.branch);
    s += plate_virial(w.p.pos, w.p.force, w.p.body, w.walls, w.p.radius, w.plates);
    benchmark::DoNotOptimize(s);
  }
  const double P = double(w.pairs.size());
  report(state, P, "pair", P * 48 + double(w.p.size()) * (24 + 24 + 1 + 8 + 2 * 32));
}

// The cost of starting a loop: parallel_ranges over 8 chunks of about 2 us of work each (a loop of the
// N = 1000 step), after 5 us of serial work (the step's serial parts between its loops); range(0) = 1: the
// team of kernels/team.hpp, 0: TBB's parallel_for. On 2 threads the ideal is 8 us + 5 us; on one, 16 + 5.
// Counter off_caller: the share of the chunks run by another thread than the caller.
void spin_for(double us) {
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  while (std::chrono::duration<double, std::micro>(clock::now() - t0).count() < us) {
  }
}
void BM_ForkJoin(benchmark::State& state) {
  Threads t(state);
  tbb_loops = state.range(0) == 0;
  const auto caller = std::this_thread::get_id();
  std::atomic<long> off{0}, all{0};
  for (auto _ : state) {
    spin_for(5);
    parallel_ranges(8, 1, [&](std::size_t b, std::size_t e) {
      spin_for(2.0 * double(e - b));
      all += long(e - b);
      if (std::this_thread::get_id() != caller) off += long(e - b);
    });
  }
  tbb_loops = false;
  state.counters["off_caller"] = double(off) / double(std::max<long>(1, all));
}

}  // namespace

BENCHMARK(BM_ForkJoin)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMicrosecond)->MinTime(0.5)->UseRealTime();
// tiles per axis (1, 2, 4 -> N = 1000, 8000, 64000) and threads
#define DENSUS_KERNEL_BENCH(name) \
  BENCHMARK(name)->ArgsProduct({{1, 2, 4}, {1, 2}})->Unit(benchmark::kMicrosecond)->MinTime(0.5)->UseRealTime()
DENSUS_KERNEL_BENCH(BM_Neighbours);
DENSUS_KERNEL_BENCH(BM_NeighbourRebuild);
DENSUS_KERNEL_BENCH(BM_Contact);
DENSUS_KERNEL_BENCH(BM_Walls);
DENSUS_KERNEL_BENCH(BM_Gather);
DENSUS_KERNEL_BENCH(BM_Integrate);
DENSUS_KERNEL_BENCH(BM_IntegrateInverse);
DENSUS_KERNEL_BENCH(BM_Stress);
BENCHMARK(BM_ContactMorton)->ArgsProduct({{4}, {1, 2}})->Unit(benchmark::kMicrosecond)->MinTime(0.5)->UseRealTime();
BENCHMARK(BM_GatherMorton)->ArgsProduct({{4}, {1, 2}})->Unit(benchmark::kMicrosecond)->MinTime(0.5)->UseRealTime();
