// Energy budget of a shear run (ecs/systems/energy.cpp, kernels/energy.hpp): the work of the plates equals the
// Coulomb slip dissipation + the films' work + the change of kinetic and elastic energy, to the integrator's
// truncation error. Shown on one prepared packing (N = 100) sheared over the same time at dt and dt/2:
//  - dry: the residual over the plates' work is below 2e-3 at step_factor 0.2 (measured 8.3e-4) and falls
//    as dt^2 (measured ratio 4.0 for dt/2): second order, the leapfrog's own;
//  - lubricated (implicit films, Maxwell normal term): below 2e-5 (first
//    order, the theta-point drag and the exponential Maxwell update).
// (measured: dry 8.3e-4 and 2.1e-4, ratio 4.01; lubricated 5.4e-6 and 2.3e-6)
// Without the slip term the dry books would miss 94 % of the work (asserted: the test can fail).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "tests/scratch.hpp"

using namespace densus;

namespace {

const char* dry =
    "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.05\n"
    "[run]\nsteps = 0\nobserve_interval = 500\nsnapshot_interval = 100000\n[output]\nprogress = false\nenergy_budget = true\n";

const char* lub =
    "[particles]\ncount = 100\nseed = 3\n[shear]\ninertial_number = 0.14\n[fluid]\nviscous_number = 0.21\n"
    "[lubrication]\npairs = \"triangulation\"\nviscoelastic = true\nrolling_prefactor = 0.15\n"
    "[run]\nsteps = 0\nobserve_interval = 500\nsnapshot_interval = 100000\n[output]\nprogress = false\nenergy_budget = true\n";

std::string run(const char* text, const std::string& dir, std::initializer_list<std::string> sets,
                Observables* obs = nullptr) {
  std::filesystem::remove_all(dir);
  Scene s = load_scene_text(text, "energy.toml");
  for (const std::string& a : sets) s.set(a);
  RunOptions opt;
  opt.out_dir = dir;
  opt.threads = 1;
  opt.quiet = true;
  Simulation sim(s, opt);
  sim.run();
  if (obs) *obs = sim.observables();
  return dir + "/run.h5";
}

struct Books {
  double work, slip, film, kinetic, elastic, residual;
};

Books last(const Observables& o) {
  auto v = [&](const char* n) { return o[n].back(); };
  return {v("work_plates"),    v("dissipation_slip"), v("dissipation_lub"),
          v("energy_kinetic"), v("energy_elastic"),   v("energy_residual")};
}

// Shears the prepared packing for `steps` steps at step_factor `f`, observing at the end only.
Books shear(const char* text, const std::string& packing, const std::string& dir, double f, int steps) {
  Observables o;
  run(text, dir,
      {"particles.file=\"" + packing + "\"", "prepare.enabled=false", "time.step_factor=" + std::to_string(f),
       "run.steps=" + std::to_string(steps), "run.observe_interval=" + std::to_string(steps)},
      &o);
  return last(o);
}

}  // namespace

TEST(EnergyBudget, DryRunClosesToSecondOrderInDt) {
  const std::string base = scratch_dir("energy_dry");
  const std::string packing = run(dry, base + "_prep", {});
  const Books a = shear(dry, packing, base + "_a", 0.2, 4000);
  const Books b = shear(dry, packing, base + "_b", 0.1, 8000);
  for (const Books& x : {a, b}) {
    EXPECT_GT(x.work, 0);
    EXPECT_GT(x.slip, 0.5 * x.work);  // friction takes most of the work: without it nothing closes
    EXPECT_LT(x.slip, x.work);
    EXPECT_EQ(x.film, 0);
    EXPECT_GT(x.kinetic, 0);
    EXPECT_GT(x.elastic, 0);
  }
  EXPECT_LT(std::abs(a.residual), 2e-3 * a.work) << a.residual;
  EXPECT_LT(std::abs(b.residual), 0.6e-3 * b.work) << b.residual;
  // the order: halving dt divides the residual by about 4
  const double ratio = (a.residual / a.work) / (b.residual / b.work);
  std::printf("dry: residual/work %.3e (dt), %.3e (dt/2), ratio %.2f; slip/work %.3f\n", a.residual / a.work,
              b.residual / b.work, ratio, a.slip / a.work);
  EXPECT_GT(ratio, 3.0) << ratio;
  EXPECT_LT(ratio, 5.5) << ratio;
  for (const char* s : {"_prep", "_a", "_b"}) std::filesystem::remove_all(base + s);
}

TEST(EnergyBudget, LubricatedRunCloses) {
  const std::string base = scratch_dir("energy_lub");
  const std::string packing = run(dry, base + "_prep", {});
  const Books a = shear(lub, packing, base + "_a", 0.2, 1500);
  const Books b = shear(lub, packing, base + "_b", 0.1, 3000);
  for (const Books& x : {a, b}) {
    EXPECT_GT(x.film, 0.5 * x.work);  // the films take most of the work at Iv = 0.21
    EXPECT_GT(x.slip, 0);
    EXPECT_LT(x.slip + x.film, x.work);
  }
  std::printf("lubricated: residual/work %.3e (dt), %.3e (dt/2); film/work %.3f\n", a.residual / a.work,
              b.residual / b.work, a.film / a.work);
  EXPECT_LT(std::abs(a.residual), 2e-5 * a.work) << a.residual;
  EXPECT_LT(std::abs(b.residual), 2e-5 * b.work) << b.residual;
  EXPECT_LT(std::abs(b.residual), std::abs(a.residual));  // at least first order
  for (const char* s : {"_prep", "_a", "_b"}) std::filesystem::remove_all(base + s);
}

// shear.rate_control = "rate": the plates' speed follows the gap at every step, and the plate work is still the
// forces times the plates' actual displacements, so the books close as tightly as with the fixed speed (the same
// prepared packing, the same steps; the rate mode's residual within twice the velocity mode's and under the
// bounds above). The start-up dilates the packing, so the plates' speed changes along the run.
TEST(EnergyBudget, RateControlledRunClosesAsTheVelocityControlledOne) {
  const std::string base = scratch_dir("energy_rate");
  const std::string packing = run(dry, base + "_prep", {});
  for (const char* text : {dry, lub}) {
    const bool wet = text == lub;
    const int steps = wet ? 1500 : 4000;
    auto go = [&](const char* mode, const std::string& dir, Observables* o) {
      run(text, dir,
          {"particles.file=\"" + packing + "\"", "prepare.enabled=false", "run.steps=" + std::to_string(steps),
           "run.observe_interval=" + std::to_string(steps / 10), std::string("shear.rate_control=") + mode},
          o);
      return last(*o);
    };
    Observables ov, orate;
    const Books v = go("velocity", base + "_v", &ov), r = go("rate", base + "_r", &orate);
    const double rv = std::abs(v.residual / v.work), rr = std::abs(r.residual / r.work);
    std::printf("%s: residual/work %.3e (velocity), %.3e (rate); gap change %.3e\n", wet ? "lubricated" : "dry", rv,
                rr, orate["H"].back() / orate["H"].front() - 1);
    EXPECT_GT(std::abs(orate["H"].back() / orate["H"].front() - 1), 5e-4);  // V changed with the gap
    EXPECT_GT(r.work, 0);
    EXPECT_LT(rr, wet ? 2e-5 : 2e-3);
    EXPECT_LT(rr, 2 * rv + 1e-7);
    std::filesystem::remove_all(base + "_v");
    std::filesystem::remove_all(base + "_r");
  }
  std::filesystem::remove_all(base + "_prep");
}
