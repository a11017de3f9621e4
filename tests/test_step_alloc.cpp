// No heap allocation in the step loop: between neighbour rebuilds, a shear step of the dry
// and of the lubricated (triangulation pairs, implicit drag) cell allocates nothing; every buffer is
// sized at a rebuild or once. Counted by replacing the global operator new for this test binary (a
// counter and a flag, no behaviour change). Steps that rebuild the neighbours (new pair table, new
// mesh) or record observables (the series grow) may allocate and are not counted.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"

// Not under AddressSanitizer or ThreadSanitizer: their runtimes own operator new/delete (a replacement
// here makes ASan report every library-side delete as an alloc-dealloc mismatch), and the property is
// the Release build's; the tests skip there.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define DENSUS_COUNT_ALLOCATIONS 0
#else
#define DENSUS_COUNT_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

#if DENSUS_COUNT_ALLOCATIONS
void* operator new(std::size_t n) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// Every operator new above takes its memory from malloc, so free is the matching release.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif

using namespace densus;

namespace {

// Allocations of the steps that neither rebuild the neighbours nor record observables.
long allocations_between_rebuilds(const char* extra, int steps) {
  if (!DENSUS_COUNT_ALLOCATIONS) return 0;  // the callers skip first
  Scene s = load_scene_text(std::string("[particles]\ncount = 300\nseed = 5\n[shear]\ninertial_number = 0.1\n") +
                                "[run]\nobserve_interval = 50\n" + extra,
                            "alloc.toml");
  Simulation sim(s, RunOptions{});
  sim.setup_particles();
  sim.confine();
  sim.begin_shear();
  for (int k = 0; k < 5; ++k) sim.step();  // first build and first use of every buffer
  long total = 0;
  int counted = 0;
  for (int k = 0; k < steps; ++k) {
    const int64_t builds = sim.world().neighbour_builds;
    const bool observes = (sim.world().step + 1) % 50 == 0;
    allocations = 0;
    counting = true;
    sim.step();
    counting = false;
    if (sim.world().neighbour_builds == builds && !observes) {
      total += allocations;
      ++counted;
    }
  }
  EXPECT_GT(counted, steps / 2);
  return total;
}

}  // namespace

#define DENSUS_SKIP_UNDER_SANITIZER() \
  if (!DENSUS_COUNT_ALLOCATIONS) GTEST_SKIP() << "operator new is the sanitizer's in this build"

TEST(StepLoop, DryStepAllocatesNothingBetweenRebuilds) {
  DENSUS_SKIP_UNDER_SANITIZER();
  EXPECT_EQ(allocations_between_rebuilds("", 200), 0);
}

TEST(StepLoop, LubricatedStepAllocatesNothingBetweenRebuilds) {
  DENSUS_SKIP_UNDER_SANITIZER();
  EXPECT_EQ(allocations_between_rebuilds(
                "[fluid]\nviscous_number = 0.2\n[lubrication]\npairs = \"triangulation\"\n", 100),
            0);
}
