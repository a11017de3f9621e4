// A persistent team of threads for the step's short parallel loops (kernels/grain.hpp). At N = 1000 a dry
// step is about 0.1 ms cut into about ten loops of 2-60 us. TBB hands each loop to its worker through its
// task scheduler, and a worker that finds no work leaves the arena and sleeps until the next loop wakes it
// (bench/RESULTS.md, "Thread scaling of the dry step", measures the two). Here an idle team thread spins on a
// generation counter for team_spin_us (long enough to cover the serial parts between the loops of a step)
// before it sleeps on a futex (std::atomic::wait), so a loop starts with one cache-line write.
//
// Thread t owns the t-th contiguous share of the chunks and takes them from its own counter first, so that
// every loop of a step gives a thread the same particles and the pairs of about the same particles (the
// pairs are sorted by their first particle): the data stay in that core's cache from loop to loop and from
// step to step. A thread done with its share takes the chunks left in the others' (from their counters), so
// a team thread that has not entered the loop (asleep, or not scheduled on a busy machine) never holds the
// caller up: the caller then runs those chunks itself. (A thread preempted after it entered is waited for.) Results never depend on who
// runs a chunk: every kernel writes per item, and reductions keep a fixed tree (fixed_reduce).
//
// Synchronisation, all in std::atomic (ThreadSanitizer follows it, tests/tsan_canary.cpp):
//  - ticket_ = generation << 32 | closed bit | threads inside. The caller writes the job, then stores the
//    ticket with release; a team thread enters with an acquiring compare-exchange that fails once the job
//    is closed or replaced, so no thread ever reads the fields of another job;
//  - chunks are handed out by a relaxed counter (atomicity only: a release there would order chunks that
//    run at the same time and hide their races from TSan);
//  - the caller closes the ticket when the chunks are gone and waits for the threads inside to leave
//    (their releasing decrements carry their writes to it).
// ThreadSanitizer builds deal the chunks round-robin instead (chunk c on thread c mod T) and the caller
// waits for every helper: each loop then really runs on all threads, so a race between chunks is seen on
// every run (the canary tests/tsan_canary.cpp), not only when a helper happened to be awake.
#pragma once
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <thread>
#include <vector>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace densus {

// Microseconds an idle team thread waits spinning for the next loop before it sleeps.
inline double team_spin_us = 200;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

#if defined(__SANITIZE_THREAD__)
inline constexpr bool team_deals_chunks = true;
#else
inline constexpr bool team_deals_chunks = false;
#endif

class Team {
 public:
  // chunk(c) for every c in [0, chunks), on the caller and up to T - 1 team threads. False (nothing run)
  // when the team is busy (a loop inside a chunk, or another thread's loop): the caller then runs it alone.
  template <class F>
  bool try_run(std::size_t T, std::size_t chunks, const F& chunk) {
    if (member || busy_.exchange(true, std::memory_order_acquire)) return false;
    try {
      while (workers_.size() + 1 < std::min(T, max_threads))
        workers_.emplace_back([this, t = workers_.size()] { loop(t); });
    } catch (...) {  // no thread to be had: the loop runs on the caller, the team stays usable
      busy_.store(false, std::memory_order_release);
      return false;
    }
    T = std::min({T, workers_.size() + 1, max_threads});
    job_ = &chunk;
    call_ = [](const void* f, std::size_t c) { (*static_cast<const F*>(f))(c); };
    chunks_ = chunks;
    helpers_ = T - 1;
    error_ = nullptr;
    failed_.store(false, std::memory_order_relaxed);
    for (std::size_t t = 0; t < T; ++t) share_[t].next.store(t * chunks / T, std::memory_order_relaxed);
    if constexpr (team_deals_chunks) entered_.store(0, std::memory_order_relaxed);  // read only under TSan
    ++loops_;
    const uint32_t g = ++generation_;
    ticket_.store(uint64_t(g) << 32, std::memory_order_release);
    wake_.store(g, std::memory_order_seq_cst);
    if (sleepers_.load(std::memory_order_seq_cst) > 0) wake_.notify_all();
    member = true;
    work(0);
    member = false;
    if (team_deals_chunks)  // the helpers' chunks are theirs: wait until every one has come in
      while (entered_.load(std::memory_order_relaxed) < helpers_) std::this_thread::yield();
    ticket_.fetch_or(closed, std::memory_order_acq_rel);
    for (int spins = 0; (ticket_.load(std::memory_order_acquire) & inside_mask) != 0; ++spins)
      spins < 1024 ? cpu_relax() : std::this_thread::yield();  // a thread inside may have been preempted
    std::exception_ptr e = error_;
    busy_.store(false, std::memory_order_release);
    if (e) std::rethrow_exception(e);
    return true;
  }

  ~Team() {
    stop_.store(true, std::memory_order_seq_cst);
    wake_.store(++generation_, std::memory_order_seq_cst);
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }

  // Loops the team has run (a counter for the benchmarks: loops per step).
  uint64_t loops() const { return loops_; }

  // True on a team thread and on a caller inside its loop: a loop started there runs on its thread.
  static inline thread_local bool member = false;

 private:
  static constexpr uint64_t closed = uint64_t(1) << 31, inside_mask = closed - 1;

  // The chunks of thread t (0: the caller): its own share, then what is left of the others' (or, under TSan,
  // every T-th chunk from t).
  void work(std::size_t t) {
    auto one = [&](std::size_t c) {
      try {
        call_(job_, c);
      } catch (...) {
        if (!failed_.exchange(true, std::memory_order_relaxed)) error_ = std::current_exception();
      }
    };
    if (team_deals_chunks)
      for (std::size_t c = t; c < chunks_; c += helpers_ + 1) one(c);
    else
      for (std::size_t k = 0, T = helpers_ + 1; k < T; ++k) {  // its own share, then the others' in turn
        const std::size_t u = (t + k) % T, end = (u + 1) * chunks_ / T;
        for (std::size_t c; (c = share_[u].next.fetch_add(1, std::memory_order_relaxed)) < end;) one(c);
      }
  }

  // The next generation after `seen`: spinning for team_spin_us, then asleep until the caller wakes it.
  uint32_t next_generation(uint32_t seen) {
    using clock = std::chrono::steady_clock;
    auto t0 = clock::now();
    for (unsigned n = 1;; ++n) {
      const uint32_t g = wake_.load(std::memory_order_acquire);
      if (g != seen) return g;
      cpu_relax();
      if (n % 256 != 0 || std::chrono::duration<double, std::micro>(clock::now() - t0).count() < team_spin_us) continue;
      sleepers_.fetch_add(1, std::memory_order_seq_cst);
      if (wake_.load(std::memory_order_seq_cst) == seen) wake_.wait(seen, std::memory_order_acquire);
      sleepers_.fetch_sub(1, std::memory_order_relaxed);
      t0 = clock::now();
    }
  }

  void loop(std::size_t t) {
    member = true;
    uint32_t seen = 0;
    for (;;) {
      const uint32_t g = seen = next_generation(seen);
      if (stop_.load(std::memory_order_acquire)) return;
      uint64_t tk = ticket_.load(std::memory_order_relaxed);
      bool in = false;
      while (!in && (tk >> 32) == g && !(tk & closed))
        in = ticket_.compare_exchange_weak(tk, tk + 1, std::memory_order_acquire, std::memory_order_relaxed);
      if (!in) continue;  // that loop is over (its chunks were run without this thread)
      if (t < helpers_) {
        if constexpr (team_deals_chunks) entered_.fetch_add(1, std::memory_order_relaxed);
        work(t + 1);
      }
      ticket_.fetch_sub(1, std::memory_order_release);
    }
  }

  // The job: written by the caller before the ticket's release, read only by threads inside it.
  const void* job_ = nullptr;
  void (*call_)(const void*, std::size_t) = nullptr;
  std::size_t chunks_ = 0, helpers_ = 0;
  std::exception_ptr error_;
  uint32_t generation_ = 0;  // the caller's copy (under busy_)
  uint64_t loops_ = 0;

  alignas(64) std::atomic<uint64_t> ticket_{0};
  struct alignas(64) Share {
    std::atomic<std::size_t> next{0};  // the next chunk of this thread's share
  };
  static constexpr std::size_t max_threads = 256;
  Share share_[max_threads];
  alignas(64) std::atomic<std::size_t> entered_{0};
  alignas(64) std::atomic<uint32_t> wake_{0};
  std::atomic<int> sleepers_{0};
  std::atomic<bool> busy_{false}, stop_{false}, failed_{false};
  std::vector<std::thread> workers_;
};

inline Team team;

}  // namespace densus
