// What a run will need, estimated before anything is built (`densus check`, the first line of `densus run`):
// its memory from N, the pairs expected per particle and the bytes of the components (the particle and pair
// tables of ecs/world.hpp and ecs/pair_fields.hpp; the pore network of a coupled run), and its time from the
// steps the scene asks times a cost per particle-step by physics, measured on this project's 2-core machine.
// Header only: the command line and the tests include it.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>

#include "ecs/settings.hpp"
#include "ecs/workspace.hpp"
#include "ecs/world.hpp"

namespace densus {

// Particle-steps per second of a whole run, by physics, at the N they were measured at (interpolated in log N
// between the points, extrapolated as noted). The one place these figures live; each with its source.
struct StepRate {
  double n, rate;
};
// Dry (contacts, plates, Morton reorder): bench/results/performance.md, "Whole steps", 1 thread (the thread
// trial keeps 1 at N = 1000): 9.85e6 at N = 1000, 6.3e6 at 8000, 6.1e6 at 64 000, 5.4e6 at 100 000; whole runs
// of scenes/shear_dry.toml measured 7.5e6 at N = 8000-32 000 (bench/results/log.md). Flat beyond 100 000.
inline constexpr StepRate kDryRates[] = {{1000, 1.0e7}, {8000, 7.5e6}, {32000, 7.5e6}, {100000, 5.4e6}};
// Lubricated (triangulation pairs, the four terms, implicit solve): about 1e6 at N = 1000 (scenes/shear_lub.toml;
// the step benchmark gives 0.59e6 at Iv = 0.21, performance.md); larger N as the dry rate falls.
inline constexpr double kLubricatedRate1000 = 1.0e6;
// Coupled full model (DEM-PFV, scenes/shear_pfv.toml): 0.65e6 at N = 1000 and 0.32e6 at 8000 on 2 threads
// (bench/peers/pfv_threads.sh; bench/results/pore_flow.md, "Cost"). Beyond 8000 as N^(-1/3): the pressure solve
// streams the Cholesky factor, whose n^(4/3) nonzeros make it the step's largest part there.
inline constexpr StepRate kCoupledRates[] = {{1000, 0.65e6}, {8000, 0.32e6}};

// Pairs per particle: listed in a dry run (contacts within the Verlet skin: 3.79 at N = 1000 and 8000, the
// reference scene); with triangulation lubrication, the union of the contacts and the mesh edges (7.25 at
// N = 1000: bench/results/performance.md); with the cut-off, the spheres within it (about as many).
inline constexpr double kDryPairsPerParticle = 3.8, kLubricatedPairsPerParticle = 7.3;
// The pore network of a coupled run: about 6 pores (tetrahedra) and 12 throats (facets) per sphere; the Cholesky
// factor has about 3.7 n^(4/3) nonzeros for n pores (nested dissection in 3D: 3.3e5 at N = 1000, 6.5e6 at
// N = 8000, bench/results/log.md "DEM-PFV solve cost"), stored padded by about 1.4 (supernodal), 12 bytes each.
inline constexpr double kPoresPerSphere = 6, kThroatsPerSphere = 12, kFactorFill = 3.7, kFactorPadding = 1.4;

// Bytes measured beyond the components: the process itself (libraries, HDF5, the thread pool: the peak RSS of
// an N = 1000 dry run less its components), the factor by which the components' resident size exceeds their
// sum (vector capacity, the rebuild's second pair table, the reorder's and the snapshot's copies, kernel
// scratch), fitted to the peak RSS of dry runs of 2e5 and 1e6 spheres (1.72-1.74; 2.4 at N = 27 000, where the
// observables and the frames weigh more), and per sphere of a kept regular triangulation (CGAL cells and
// vertices with the periodic images) and of a pore network (pores, throats, the matrix, the solver's and the
// lagged build's copies). A coupled process also holds a fixed part (CHOLMOD, METIS and BLAS workspaces, the
// build thread). The coupled figures are fitted to the peak RSS of scenes/shear_pfv.toml at N = 1000 (83.5 MB
// at strain 3) and N = 8000 (448 MB, 400 shear steps): bench/results/reliability.md, "Large requests".
inline constexpr double kBaseBytes = 25e6, kComponentOverhead = 1.75, kMeshBytesPerSphere = 1500,
                        kNetworkBytesPerSphere = 10600, kCoupledBaseBytes = 22e6;

namespace estimate_detail {
template <class V>
constexpr std::size_t element() {  // bytes of one element of a component vector (or of an array of them)
  using T = std::remove_all_extents_t<V>;
  return sizeof(typename T::value_type) * (std::is_array_v<V> ? std::extent_v<V> : 1);
}
inline double interpolate(const StepRate* r, std::size_t k, double n) {  // in log N, flat outside
  if (n <= r[0].n) return r[0].rate;
  for (std::size_t q = 1; q < k; ++q)
    if (n <= r[q].n) {
      const double t = std::log(n / r[q - 1].n) / std::log(r[q].n / r[q - 1].n);
      return r[q - 1].rate * std::pow(r[q].rate / r[q - 1].rate, t);
    }
  return r[k - 1].rate;
}
}  // namespace estimate_detail

// Bytes per particle of the components a scene's run holds (its per-particle vectors).
inline double particle_bytes(const Settings& s) {
  using namespace estimate_detail;
  double b = element<decltype(Particles::pos)>() + element<decltype(Particles::vel)>() +
             element<decltype(Particles::omega)>() + element<decltype(Particles::force)>() +
             element<decltype(Particles::torque)>() + element<decltype(Particles::radius)>() +
             element<decltype(Particles::mass)>() + element<decltype(Particles::inertia)>() +
             element<decltype(Particles::id)>() + element<decltype(Particles::body)>();
  b += element<decltype(WallContacts::spring)>() + element<decltype(WallContacts::force)>() +
       element<decltype(WallContacts::torque)>() + element<decltype(WallContacts::gap)>() +
       element<decltype(WallContacts::slip)>();
  b += element<decltype(World::ref_pos)>() + element<decltype(PairIndex::offsets)>();
  if (s.lubrication) {
    b += element<decltype(World::lub_rate)>();
    if (s.lub.implicit)  // the solve's twelve Vec3 vectors, its 12 block-inverse doubles and the counts
      b += 12 * element<decltype(LubSolverWork::x_v)>() + 12 * element<decltype(LubSolverWork::block_inv)>() +
           element<decltype(LubSolverWork::vis_count)>();
  }
  if (s.fluid_coupling)
    b += element<decltype(Fluid::force)>() + element<decltype(Fluid::build_pos)>() +
         (s.flow_rebuild_lag > 0 ? element<decltype(Fluid::next_pos)>() : 0);
  return b;
}

// Bytes per pair: the pair list, every field of ecs/pair_fields.hpp the scene sizes, the two CSR entries and,
// with the implicit lubrication solve, its per-pair scratch (a lane of a 16-pair block, normal, levers, slot).
inline double pair_bytes(const Settings& s) {
  using namespace estimate_detail;
  double b = element<decltype(Pairs::i)>() + element<decltype(Pairs::j)>() + 2 * element<decltype(PairIndex::entries)>();
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) \
  if (!(lub_only) || s.lubrication) b += double(sizeof(T) * (width));
  DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  if (s.lubrication && s.lub.implicit)
    b += double(sizeof(LubSolverWork::Lanes)) / LubSolverWork::Lanes::n + element<decltype(LubSolverWork::pair_n)>() +
         2 * element<decltype(LubSolverWork::pair_l)>() + element<decltype(LubSolverWork::slot)>() +
         2 * element<decltype(LubSolverWork::vis_entries)>();
  return b;
}

inline double pairs_per_particle(const Settings& s) {
  return s.lubrication ? kLubricatedPairsPerParticle : kDryPairsPerParticle;
}

struct RunEstimate {
  std::size_t particles = 0;
  double pairs = 0;                              // expected pair count
  double particle_bytes = 0, pair_bytes = 0;     // per entity
  double component_bytes = 0;                    // N particle_bytes + pairs pair_bytes, times the overhead
  double mesh_bytes = 0, network_bytes = 0, factor_bytes = 0;
  double bytes = 0;                              // everything, the process included
  int64_t prepare_steps = 0, shear_steps = 0;    // prepare_steps: a lower bound when the shear is by steps
  double prepare_rate = 0, shear_rate = 0;       // particle-steps per second
  double seconds = 0;
  bool beyond_measured = false;                  // N outside the measured rates: extrapolated
};

// Steps of the confinement: the top plate comes down at prepare.plate_speed from the initial gap H0 to that of
// the packing at box.solid_fraction, then settles; 1.3 times the travel's steps (N = 1000: 26 800 steps for
// the 20 200 of the travel; N = 8000: 56 800 for 40 400: the reference scene, dry).
inline int64_t preparation_steps(const Settings& s, double solid_volume, double Lx, double Lz, double H0,
                                 double final_fraction) {
  if (!s.prepare || s.lees_edwards) return 0;  // Lees-Edwards: the cell height relaxes; no plate travel
  const double H1 = solid_volume / (final_fraction * Lx * Lz);
  const double travel = std::max(0.0, H0 - H1);
  return std::llround(1.3 * travel / (s.prepare_plate_speed * s.dt_prepare));
}

// The estimate for a scene's settings (completed: dt known), its particle count and preparation steps; a
// restart in the shear phase gives the strain (or, with run.steps, the steps) already done.
inline RunEstimate estimate_run(const Settings& s, std::size_t n, int64_t prepare_steps, double strain_done = 0,
                                int64_t steps_done = 0) {
  RunEstimate e;
  e.particles = n;
  const double N = double(n);
  e.pairs = pairs_per_particle(s) * N;
  e.particle_bytes = particle_bytes(s);
  e.pair_bytes = pair_bytes(s);
  e.component_bytes = kComponentOverhead * (N * e.particle_bytes + e.pairs * e.pair_bytes);
  if (meshed(s)) e.mesh_bytes = kMeshBytesPerSphere * N;
  if (s.fluid_coupling) {
    const double pores = kPoresPerSphere * N;
    e.network_bytes = kNetworkBytesPerSphere * N;
    // the factor in use and, with lagged builds, the next one being factorised beside it
    e.factor_bytes = (s.flow_rebuild_lag > 0 ? 2 : 1) * kFactorPadding * kFactorFill * std::pow(pores, 4.0 / 3.0) * 12;
  }
  if (s.fluid_coupling) e.network_bytes += kCoupledBaseBytes;
  e.bytes = kBaseBytes + e.component_bytes + e.mesh_bytes + e.network_bytes + e.factor_bytes;

  e.prepare_steps = prepare_steps;
  if (s.steps >= 0)
    e.shear_steps = std::max<int64_t>(0, s.steps - steps_done);
  else if (s.shear_rate > 0 && s.dt > 0)
    e.shear_steps = std::max<int64_t>(0, std::llround((s.strain - strain_done) / (s.shear_rate * s.dt)));
  using namespace estimate_detail;
  const double dry = interpolate(kDryRates, std::size(kDryRates), N);
  e.prepare_rate = dry;  // the confinement is dry
  if (s.fluid_coupling)
    e.shear_rate = N <= kCoupledRates[1].n ? interpolate(kCoupledRates, std::size(kCoupledRates), N)
                                           : kCoupledRates[1].rate * std::cbrt(kCoupledRates[1].n / N);
  else if (s.lubrication)
    e.shear_rate = kLubricatedRate1000 * dry / kDryRates[0].rate;
  else
    e.shear_rate = dry;
  e.beyond_measured = N > (s.fluid_coupling ? kCoupledRates[1].n : kDryRates[std::size(kDryRates) - 1].n);
  e.seconds = N * (double(e.prepare_steps) / e.prepare_rate + double(e.shear_steps) / e.shear_rate);
  return e;
}

// This machine's memory (sysconf), 0 when unknown.
inline double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0;
}

// The memory a run is refused beyond (unless --force): the environment's DENSUS_MEMORY_LIMIT in bytes when it
// is a positive number (a machine shared with other jobs; the tests, which cannot allocate a machine's memory
// to see the refusal), else the physical memory; 0 when unknown (nothing refused).
struct MemoryLimit {
  double bytes = 0;
  bool from_environment = false;
};
inline MemoryLimit memory_limit() {
  if (const char* e = std::getenv("DENSUS_MEMORY_LIMIT"); e && *e) {
    char* end = nullptr;
    const double b = std::strtod(e, &end);
    if (end && *end == '\0' && b > 0 && std::isfinite(b)) return {b, true};
  }
  return {physical_memory_bytes(), false};
}

inline std::string human_bytes(double b) {
  char buf[32];
  if (b >= 1e9)
    std::snprintf(buf, sizeof buf, "%.3g GB", b / 1e9);
  else
    std::snprintf(buf, sizeof buf, "%.3g MB", b / 1e6);
  return buf;
}

inline std::string human_seconds(double t) {
  char buf[48];
  if (t < 120)
    std::snprintf(buf, sizeof buf, "%.2g s", t);
  else if (t < 7200)
    std::snprintf(buf, sizeof buf, "%.2g min", t / 60);
  else if (t < 2 * 86400)
    std::snprintf(buf, sizeof buf, "%.2g h", t / 3600);
  else
    std::snprintf(buf, sizeof buf, "%.3g days", t / 86400);
  return buf;
}

// One line: "estimated memory 29 MB (this machine: 24 GB), time 42 s: about 26800 preparation and 291316 shear
// steps at 1e+07 and 1e+07 particle-steps/s".
inline std::string estimate_line(const RunEstimate& e, double machine_bytes) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "estimated memory %s%s, time %s: about %lld preparation and %lld shear steps at %.2g and %.2g "
                "particle-steps/s%s",
                human_bytes(e.bytes).c_str(),
                machine_bytes > 0 ? (" (this machine: " + human_bytes(machine_bytes) + ")").c_str() : "",
                human_seconds(e.seconds).c_str(), (long long)e.prepare_steps, (long long)e.shear_steps, e.prepare_rate,
                e.shear_rate, e.beyond_measured ? " (extrapolated beyond the N measured)" : "");
  return buf;
}

// The lines `densus check` prints: the expected pairs, the memory by part and the time by phase.
inline std::string estimate_text(const RunEstimate& e, const Settings& s, double machine_bytes) {
  char buf[1200];
  std::string out;
  std::snprintf(buf, sizeof buf, "estimated pairs: %.3g (%.2g per particle, %s)\n", e.pairs, e.pairs / double(e.particles),
                s.lubrication ? (s.triangulation ? "contacts and triangulation edges" : "within the lubrication cut-off")
                              : "contacts within the Verlet skin");
  out += buf;
  std::string parts;
  if (e.mesh_bytes > 0) parts += " + triangulation " + human_bytes(e.mesh_bytes);
  if (e.network_bytes > 0)
    parts += " + pore network " + human_bytes(e.network_bytes) + " (with " + human_bytes(kCoupledBaseBytes) +
             " of solver workspaces)";
  if (e.factor_bytes > 0) parts += " + Cholesky factor " + human_bytes(e.factor_bytes) + " (" +
                                   (s.flow_rebuild_lag > 0 ? "two, " : "") + "~n^(4/3) for n pores)";
  std::snprintf(buf, sizeof buf,
                "estimated memory: %s%s = process %s + components %s (%.3g x (%zu particles x %.0f B + %.3g pairs x "
                "%.0f B))%s\n",
                human_bytes(e.bytes).c_str(),
                machine_bytes > 0 ? (" of this machine's " + human_bytes(machine_bytes)).c_str() : "",
                human_bytes(kBaseBytes).c_str(), human_bytes(e.component_bytes).c_str(), kComponentOverhead,
                e.particles, e.particle_bytes, e.pairs, e.pair_bytes, parts.c_str());
  out += buf;
  std::snprintf(buf, sizeof buf,
                "estimated time: %s = about %lld preparation steps at %.2g particle-steps/s (dry) + %lld shear steps at "
                "%.2g (%s)%s; rates of this project's 2-core machine (ecs/run_estimate.hpp)\n",
                human_seconds(e.seconds).c_str(), (long long)e.prepare_steps, e.prepare_rate,
                (long long)e.shear_steps, e.shear_rate,
                s.fluid_coupling ? "coupled" : s.lubrication ? "lubricated" : "dry",
                e.beyond_measured ? ", extrapolated beyond the N measured" : "");
  out += buf;
  return out;
}

}  // namespace densus
