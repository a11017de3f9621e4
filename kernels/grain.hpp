// Parallel loops sized by work. A loop of n items on T threads is cut into chunks of about
// n / (4 T) items (four chunks per thread balance the load of uneven pairs), never fewer than a
// floor below which the cost of a chunk is comparable to the work; on one thread, or when the whole
// loop is under the floor, it runs on the calling thread. At N = 1000 (3700 pairs, a step of about
// 0.1 ms) this lets the second thread share every loop (fixed grains of 4096 pairs and 2048 particles
// would keep the whole N = 1000 step on one thread). The floors were sized for TBB's hand-off (about
// 1 us a chunk); the team's (kernels/team.hpp) is cheaper, so they may be larger than it needs.
// Results never depend on the chunking: every kernel writes per item, in a fixed order. The floors
// are variables, not constants, so that a test can make every loop split into many chunks on a small
// system (the determinism tests); set them before a run, never while one is going.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <utility>
#include <vector>

// The loops run on the persistent team of kernels/team.hpp (std::atomic synchronisation, which ThreadSanitizer
// follows: Debian's oneTBB is not instrumented, so under TSan its task hand-off would hide nothing but flag
// every loop's captures). tbb_loops = true runs parallel_ranges and fixed_reduce through TBB instead (the
// benchmarks' A/B of the hand-off, bench/bench_step.cpp); never in TSan builds. TBB keeps the thread count
// (tbb::global_control, worker_count below).
#include "kernels/team.hpp"
#if defined(__SANITIZE_THREAD__)
#define DENSUS_STD_THREADS 1
#endif

namespace densus {

// Floors of the chunk sizes (items of a pair loop and of a particle loop).
inline std::size_t pair_grain = 256;
inline std::size_t particle_grain = 128;
// Pieces of the fixed-order sums (kernels/energy.cpp) and maxima (kernels/cell_list.cpp): a constant in a run, so
// that the bits of a sum do not depend on the machine; tests lower it to split small systems.
inline std::size_t reduce_grain = 2048;
// The loops through TBB (parallel_for, parallel_deterministic_reduce) rather than the team: same results.
inline bool tbb_loops = false;

// Set while another thread of the run works on its own (a pore network built in the background,
// flow/pore_flow.cpp, which clears it when it finishes): the step's loops then take at most this many threads
// (0: no cap). Chunking never changes results, so the cap changes only the speed.
inline std::atomic<std::size_t> thread_cap{0};

inline std::size_t worker_count() {
  const std::size_t n =
      std::min<std::size_t>(std::size_t(tbb::this_task_arena::max_concurrency()),
                            tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const std::size_t cap = thread_cap.load(std::memory_order_relaxed);
  return cap > 0 ? std::min(n, cap) : n;
}

inline std::size_t work_grain(std::size_t n, std::size_t floor) {
  return std::max(floor, n / (4 * std::max<std::size_t>(1, worker_count())));
}
inline std::size_t pair_grain_for(std::size_t n) { return work_grain(n, pair_grain); }
inline std::size_t particle_grain_for(std::size_t n) { return work_grain(n, particle_grain); }

// f(begin, end) over [0, n) in chunks of `grain` items (the last one shorter; one call when n <= grain, on
// one thread, or inside another loop's chunk). The range form lets a kernel keep its loop body in one
// function the compiler sees.
template <class F>
void parallel_ranges(std::size_t n, std::size_t grain, const F& f) {
  if (n == 0) return;
  grain = std::max<std::size_t>(grain, 1);
  const std::size_t T = worker_count();
  if (n <= grain || T <= 1) return f(std::size_t(0), n);
#ifndef DENSUS_STD_THREADS
  if (tbb_loops)
    return tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                             [&](const tbb::blocked_range<std::size_t>& r) { f(r.begin(), r.end()); });
#endif
  const std::size_t chunks = (n + grain - 1) / grain;
  if (!team.try_run(std::min(T, chunks), chunks, [&](std::size_t c) { f(c * grain, std::min(n, (c + 1) * grain)); }))
    f(std::size_t(0), n);
}

// f(k) for k in [0, n), in chunks of at least `grain` indices.
template <class F>
void parallel_for_each(std::size_t n, std::size_t grain, const F& f) {
  parallel_ranges(n, grain, [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) f(k);
  });
}

// body(begin, end, identity) over pieces of [0, n), joined as join(left, right): the pieces and the tree of
// tbb::parallel_deterministic_reduce on a blocked_range of `grain` (a range of more than `grain` items is
// halved at begin + size / 2; each piece starts from the identity; a parent joins its left and right values),
// so the bits are the same on any thread count. A range of at most `grain` items is one piece: no loop is
// started for it (at N = 1000 every sum of the dry step is one piece). Larger ones: the pieces on the team,
// their values in a per-thread buffer (grown once: no allocation in the step loop), then the tree's joins.
template <class T, class Body, class Join>
T fixed_reduce(std::size_t n, std::size_t grain, T identity, const Body& body, const Join& join) {
  grain = std::max<std::size_t>(grain, 1);
  if (n <= grain) return n == 0 ? identity : body(std::size_t(0), n, identity);
#ifndef DENSUS_STD_THREADS
  if (tbb_loops)
    return tbb::parallel_deterministic_reduce(
        tbb::blocked_range<std::size_t>(0, n, grain), identity,
        [&](const tbb::blocked_range<std::size_t>& r, T v) { return body(r.begin(), r.end(), v); }, join);
#endif
  // The tree serially: on one thread and inside another loop's chunk (whose thread's buffers are in use).
  auto serial = [&](const auto& self, std::size_t b, std::size_t e) -> T {
    if (e - b <= grain) return body(b, e, identity);
    T left = self(self, b, b + (e - b) / 2);
    return join(left, self(self, b + (e - b) / 2, e));
  };
  if (worker_count() <= 1 || Team::member) return serial(serial, std::size_t(0), n);
  static thread_local std::vector<std::pair<std::size_t, std::size_t>> pieces_buffer;
  static thread_local std::vector<T> value_buffer;
  // This thread's buffers, by pointer: a lambda run on another thread that named them would get that thread's.
  auto* const P = &pieces_buffer;
  auto* const V = &value_buffer;
  auto& pieces = *P;
  auto& value = *V;
  pieces.clear();
  auto split = [&](const auto& self, std::size_t b, std::size_t e) -> void {
    if (e - b <= grain) return void(pieces.emplace_back(b, e));
    self(self, b, b + (e - b) / 2), self(self, b + (e - b) / 2, e);
  };
  split(split, 0, n);
  value.assign(pieces.size(), identity);
  parallel_for_each(pieces.size(), 1,
                    [&, P, V](std::size_t k) { (*V)[k] = body((*P)[k].first, (*P)[k].second, identity); });
  std::size_t next = 0;
  auto tree = [&](const auto& self, std::size_t b, std::size_t e) -> T {
    if (e - b <= grain) return value[next++];
    T left = self(self, b, b + (e - b) / 2);
    return join(left, self(self, b + (e - b) / 2, e));
  };
  return tree(tree, 0, n);
}

}  // namespace densus
