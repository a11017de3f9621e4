// densus: run or check a scene (docs/interfaces.md, "Command line"). CLI11 parses the command line.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ecs/io/h5.hpp"
#include "ecs/io/restart_plan.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/progress.hpp"
#include "ecs/run_estimate.hpp"
#include "ecs/setup.hpp"
#include "ecs/simulation.hpp"
#include "kernels/stress.hpp"

using namespace densus;

namespace {

// The scene of a command: the file, or the one stored in a run file for --restart; then the --set's.
Scene resolve_scene(const std::string& path, const RunOptions& opt, const std::vector<std::string>& sets) {
  Scene scene;
  if (!opt.restart.empty()) {
    if (!path.empty()) throw SceneError("--restart takes its scene from the run file; give no SCENE");
    scene = load_scene_text(read_scene_toml(opt.restart), opt.restart + ":/parameters/scene");
  } else {
    if (path.empty()) throw SceneError("no scene file given");
    scene = load_scene_file(path);
  }
  for (const auto& s : sets) scene.set(s);
  return scene;
}

// DIR-2, DIR-3, ...: the first that does not exist ("." is named by its path, so that the sibling is one).
std::string free_sibling(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  std::string base = fs::path(dir).lexically_normal().string();
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  if (const auto name = fs::path(base).filename(); name.empty() || name == "." || name == "..")
    base = fs::weakly_canonical(fs::absolute(dir), ec).string();
  for (int k = 2;; ++k)
    if (!fs::exists(base + "-" + std::to_string(k))) return base + "-" + std::to_string(k);
}

// A directory holds a run when it has run.h5 or summary.json. `densus run` never replaces one unasked: a
// finished run is a result, and a restart continued into the directory it came from would truncate the
// frames of its first leg (the new run.h5 carries the observables of both legs, but only its own frames).
void refuse_to_replace(const RunOptions& opt, bool overwrite) {
  namespace fs = std::filesystem;
  const fs::path out(opt.out_dir);
  std::string found;
  for (const char* name : {"run.h5", "summary.json"})
    if (fs::exists(out / name)) found += std::string(found.empty() ? "" : ", ") + name;
  if (found.empty() || overwrite) return;
  std::error_code ec;
  bool same = false;  // --restart names this directory, or its run.h5 or restart.h5
  if (!opt.restart.empty()) {
    fs::path source(opt.restart);
    if (!fs::is_directory(source)) source = source.has_parent_path() ? source.parent_path() : fs::path(".");
    same = fs::equivalent(source, out, ec);
  }
  const std::string alt = free_sibling(opt.out_dir);
  if (same)
    throw SceneError(opt.out_dir + " holds the run that --restart continues (" + found +
                     "): writing the new leg there would replace the first leg's frames. Continue into another "
                     "directory (--out " + alt + ": its run.h5 and summary.json cover both legs' observables), or "
                     "give --overwrite to replace the first leg");
  throw SceneError(opt.out_dir + " already holds a run (" + found + "): not overwriting it. Choose another "
                   "directory (e.g. --out " + alt + "), or give --overwrite to replace it");
}

// The end of a run in a few lines (summary.json holds the whole record): status, strain, steps and wall
// time, mu and phi_bulk with their standard errors, and the inertial and viscous numbers asked for and
// those the plates' speed gave (Iv_run, I_run: what to compare with a constitutive law).
void say_summary(const std::string& dir) {
  std::ifstream in(std::filesystem::path(dir) / "summary.json");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    return;  // no summary: the run said why
  }
  auto num = [&](const char* key, const char* format = "%.4g") -> std::string {
    if (!j.contains(key) || !j[key].is_number()) return "null";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, j[key].get<double>());
    return buf;
  };
  auto with_err = [&](const char* key, const char* err) {
    std::string s = num(key);
    if (s != "null" && num(err) != "null") s += " +- " + num(err, "%.2g");
    return s;
  };
  std::fprintf(stderr, "%s: %s, strain %s in %s shear steps, %s s (wall)\n", j.value("scene", "run").c_str(),
               j.value("status", "?").c_str(), num("strain", "%.3g").c_str(), num("steps", "%.0f").c_str(),
               num("wall_seconds", "%.3g").c_str());
  if (num("mu") == "null")
    std::fprintf(stderr, "  mu, phi_bulk: no average (the averages start at run.average_from_strain = %s)\n",
                 num("average_from_strain").c_str());
  else
    std::fprintf(stderr, "  mu = %s   phi_bulk = %s\n", with_err("mu", "mu_err").c_str(),
                 with_err("phi_bulk", "phi_bulk_err").c_str());
  // Whether the averages are steady-state values (summary.json: steady, steady_reason).
  if (j.contains("steady") && j["steady"].is_boolean())
    std::fprintf(stderr, "  %s\n",
                 j["steady"].get<bool>() ? "steady: yes (MSER-5 finds the steady state, no significant trend of mu)"
                                         : ("NOT STEADY: " + j.value("steady_reason", std::string("?"))).c_str());
  const bool viscous = j.contains("Iv") && j["Iv"].is_number() && j["Iv"].get<double>() > 0;  // 0: dry
  std::fprintf(stderr, "  %sI = %s, I_run = %s  (_run: at the plates' speed over the window)\n",
               viscous ? ("Iv = " + num("Iv") + ", Iv_run = " + num("Iv_run") + ";  ").c_str() : "",
               num("I").c_str(), num("I_run").c_str());
  if (j.contains("restart_from")) {
    std::string changed;
    for (const auto& [key, v] : j["restart_changes"].items())
      changed += (changed.empty() ? "" : ", ") + key + " " + v[0].get<std::string>() + " -> " + v[1].get<std::string>();
    std::fprintf(stderr, "  continued from %s at strain %s%s%s\n", j["restart_from"].get<std::string>().c_str(),
                 num("restart_strain", "%.4g").c_str(), changed.empty() ? "" : ": ", changed.c_str());
    if (!j["restart_physics_changes"].empty())
      std::fprintf(stderr, "  the physics changed there: the averages start at strain %s\n",
                   num("average_from_strain", "%.4g").c_str());
  }
  std::fprintf(stderr, "  the whole record: %s/summary.json\n", dir.c_str());
}

// A scene's run sized before anything is built: the settings completed as the run's set-up completes them, the
// initial box and the estimate of what the run needs. A generated packing is not built (setup_without_packing:
// its radii are drawn, not placed; 10^7 spheres took minutes and 3.4 GB to place); explicit particles are read
// into `sim`, as its run reads them.
struct Sizing {
  Settings set;
  Box box;
  double H0 = 0, H1 = 0;  // the initial gap and that of the packing at box.solid_fraction
  bool packing_built = false;
  RadiusDraws draws;  // of a generated packing
  RunEstimate estimate;
};

// `from`: a restart's point (the estimate covers what is left of the run).
Sizing size_run(const Scene& scene, Simulation& sim, const RestartPoint* from) {
  Sizing z;
  double vs = 0;
  if (sim.settings().generated) {
    z.set = sim.settings();
    World w;
    z.draws = setup_without_packing(scene, z.set, w);
    vs = z.draws.solid_volume;
    z.box = w.box;
    z.H0 = w.plates[1].y - w.plates[0].y;
  } else {
    sim.setup_particles();
    z.packing_built = true;
    z.set = sim.settings();
    z.box = sim.world().box;
    z.H0 = sim.world().plates[1].y - sim.world().plates[0].y;
    vs = solid_volume(sim.world().p.radius);
  }
  z.H1 = vs / (z.set.box_solid_fraction * z.box.Lx * z.box.Lz);
  int64_t prepare = preparation_steps(z.set, vs, z.box.Lx, z.box.Lz, z.H0, z.set.box_solid_fraction);
  double strain_done = 0;
  int64_t steps_done = 0;
  if (from) {
    prepare = from->phase == Phase::shear ? 0 : std::max<int64_t>(0, prepare - from->step);
    if (from->phase == Phase::shear) strain_done = from->strain, steps_done = from->step;
  }
  z.estimate = estimate_run(z.set, z.set.particles, prepare, strain_done, steps_done);
  return z;
}

const char* physics_name(const Settings& s) {
  return s.fluid_coupling ? "coupled (DEM-PFV)" : s.lubrication ? "lubricated" : "dry";
}

// The scene key that sets N, for messages: particles.count, or the explicit particles' key.
std::string count_key(const Scene& scene, const Settings& set) {
  if (set.generated) return scene.at("particles.count") + "particles.count = " + std::to_string(set.particles);
  const char* key = scene.has("particles.inline") ? "particles.inline" : "particles.file";
  return scene.at(key) + std::to_string(set.particles) + " explicit particles";
}

// Empty when the estimate fits this machine's memory; otherwise why not, naming the key that sets N.
std::string memory_refusal(const Scene& scene, const Sizing& z) {
  const MemoryLimit limit = memory_limit();
  if (!(limit.bytes > 0) || z.estimate.bytes <= limit.bytes) return "";
  return count_key(scene, z.set) + " needs an estimated " + human_bytes(z.estimate.bytes) + " of memory, more than " +
         (limit.from_environment ? "DENSUS_MEMORY_LIMIT = " + human_bytes(limit.bytes)
                                 : "this machine's " + human_bytes(limit.bytes) + " (physical memory)") +
         ": lower the count, or give --force to run anyway";
}

// The confinement's estimated steps beyond prepare.max_steps: the run would fail there.
std::string preparation_warning(const Scene& scene, const Sizing& z) {
  if (z.estimate.prepare_steps <= z.set.prepare_max_steps) return "";
  char b[400];
  std::snprintf(b, sizeof b,
                "the confinement needs about %lld steps (the top plate comes down from H = %.4g m to about %.4g m at "
                "prepare.plate_speed = %.3g m/s, then the packing settles), more than prepare.max_steps = %lld: the run "
                "would stop there. Raise prepare.max_steps or prepare.plate_speed",
                (long long)z.estimate.prepare_steps, z.H0, z.H1, z.set.prepare_plate_speed,
                (long long)z.set.prepare_max_steps);
  return scene.at("prepare.max_steps") + b;
}

// The first line of `densus run`: what it is about to do and what that will take.
std::string run_line(const Sizing& z) {
  char head[200];
  std::snprintf(head, sizeof head, "%s: %zu spheres (%s, %s): ", z.set.scene_name.c_str(), z.set.particles,
                z.set.generated ? "generated" : "explicit", physics_name(z.set));
  return head + estimate_line(z.estimate, physical_memory_bytes());
}

int check(const Scene& scene, const RunOptions& opt, bool force) {
  std::unique_ptr<RestartPlan> plan;
  if (!opt.restart.empty()) {  // what the restart would change (refused keys and passed strains throw here)
    plan = std::make_unique<RestartPlan>(plan_restart(opt.restart, scene));
    std::printf("restart: %s at %s step %lld (strain %.6g)\n", plan->point.files.run.c_str(),
                plan->point.phase == Phase::shear ? "shear" : "preparation", (long long)plan->point.step,
                plan->point.strain);
    if (plan->physics_changed())
      std::printf("restart: the physics changes: %s (the averages start at the restart at the earliest)\n",
                  plan->list(RestartKind::physics).c_str());
    if (const std::string run = plan->list(RestartKind::run); !run.empty())
      std::printf("restart: also changed: %s\n", run.c_str());
    check_averaging_window(scene, derive_settings(scene));
  }
  Simulation sim(scene, opt);
  const Sizing z = size_run(scene, sim, plan ? &plan->point : nullptr);
  std::fputs(describe(z.set).c_str(), stdout);
  std::printf("box: L_x = %.6g m, L_z = %.6g m, initial H = %.6g m\n", z.box.Lx, z.box.Lz, z.H0);
  if (!z.packing_built)
    std::printf("packing: not built (a run places it at its start); the mean radius, dt and box above are those of "
                "its %zu radii drawn with particles.seed (smallest %.6g m, largest %.6g m)\n",
                z.draws.n, z.draws.r_min, z.draws.r_max);
  std::fputs(estimate_text(z.estimate, z.set, physical_memory_bytes()).c_str(), stdout);
  const std::string refusal = memory_refusal(scene, z);
  if (!refusal.empty() && force) std::printf("warning: %s; accepted (--force)\n", refusal.c_str());
  if (const std::string p = preparation_warning(scene, z); !p.empty()) std::printf("warning: %s\n", p.c_str());
  const Schedule sched = Schedule::build(z.set);
  std::printf("systems: ");
  for (const auto& n : sched.names()) std::printf("%s ", n.c_str());
  std::printf("\n%s", sched.describe(z.set).c_str());
  std::fflush(stdout);
  if (!refusal.empty() && !force) throw SceneError(refusal);  // what `densus run` would refuse, after the estimate
  std::printf("scene is valid\n");
  return 0;
}

// Before `densus run` builds anything: its first line (unless --quiet), the refusal of a run larger than this
// machine's memory (unless --force) and a confinement that would not finish. A restart of explicit particles is
// not sized (its particles are in its state, read by the run).
void announce_run(const Scene& scene, Simulation& sim, const RunOptions& opt, bool force) {
  std::unique_ptr<RestartPlan> plan;
  if (!opt.restart.empty()) {
    if (!sim.settings().generated) return;
    plan = std::make_unique<RestartPlan>(plan_restart(opt.restart, scene));
  }
  const Sizing z = size_run(scene, sim, plan ? &plan->point : nullptr);
  if (!opt.quiet) std::fprintf(stderr, "%s\n", run_line(z).c_str());
  if (const std::string m = memory_refusal(scene, z); !m.empty()) {
    if (!force) throw SceneError(m);
    std::fprintf(stderr, "warning: %s; running anyway (--force)\n", m.c_str());
  }
  if (const std::string p = preparation_warning(scene, z); !p.empty() && !opt.quiet)
    std::fprintf(stderr, "warning: %s\n", p.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  // No HDF5 clean-up at exit: every file is closed by its owner (checked); HDF5's own handler closed again a
  // file whose close had failed (full disk) and crashed in H5F__close_cb.
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our own messages name the file and the cause
  CLI::App app{"densus: dense fluid-grain mixtures sheared between plates (DEM, lubrication)", "densus"};
  app.set_version_flag("--version", std::string("densus ") + DENSUS_VERSION);
  app.require_subcommand(1);

  // Each subcommand binds its own variables.
  std::string scene_path, check_path;
  std::vector<std::string> sets, check_sets;
  RunOptions opt, check_opt;
  auto* run = app.add_subcommand("run", "run a scene: writes DIR/run.h5 and DIR/summary.json");
  run->add_option("scene", scene_path, "scene file (TOML)");
  run->add_option("--out", opt.out_dir, "output directory")->capture_default_str();
  run->add_option("--threads", opt.threads, "worker threads; 0: measured, the fastest of 1, 2, 4, ... up to all cores over the first shear steps (default: run.threads)")
      ->check(CLI::Range(0, 4096));
  run->add_option("--set", sets, "override a scene value, section.key=value (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run->add_option("--restart", opt.restart, "continue from the /restart state of a run.h5");
  run->add_flag("--quiet", opt.quiet, "no progress or timing table");
  bool overwrite = false, force = false;
  run->add_flag("--overwrite", overwrite, "replace the run already in --out (refused without it)");
  run->add_flag("--force", force,
                "run even when its estimated memory exceeds this machine's physical memory, or DENSUS_MEMORY_LIMIT "
                "(bytes) when set (refused without it)");

  auto* chk = app.add_subcommand("check", "validate a scene and print what it derives (N, dt, schedule)");
  chk->add_option("scene", check_path, "scene file (TOML)");
  chk->add_option("--set", check_sets, "override a scene value, section.key=value (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  chk->add_option("--restart", check_opt.restart, "check the scene stored in a run.h5");
  bool check_force = false;
  chk->add_flag("--force", check_force, "accept a scene whose estimated memory exceeds this machine's (as run --force)");

  app.add_subcommand("schema", "print the scene keys as a Markdown table");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints the help, the version or the error
    return rc == 0 ? 0 : 2;      // a usage error exits 2, as a bad scene does
  }
  try {
    if (app.got_subcommand("schema")) {
      std::fputs(schema_markdown().c_str(), stdout);
      return 0;
    }
    if (chk->parsed()) return check(resolve_scene(check_path, check_opt, check_sets), check_opt, check_force);
    refuse_to_replace(opt, overwrite);
    Scene scene = resolve_scene(scene_path, opt, sets);
    if (run->count("--threads") && opt.threads == 0) scene.set("run.threads=0");  // measured, as run.threads = 0
    opt.catch_signals = true;
    Simulation sim(scene, opt);
    announce_run(scene, sim, opt, force);
    sim.run();
    if (const int sig = sim.interrupted(); sig && !sim.state_saved()) {
      std::fprintf(stderr, "densus: %s; nothing was saved to continue from (summary.json says so)\n",
                   sim.interruption().c_str());
      return 128 + sig;
    } else if (sig) {
      // Said even with --quiet: the one line that tells how to go on. Exit 128 + signal, as a shell reports it.
      std::fprintf(stderr, "densus: %s; state saved in %s/restart.h5. Continue with: densus run --restart %s --out %s\n",
                   sim.interruption().c_str(), opt.out_dir.c_str(), opt.out_dir.c_str(),
                   free_sibling(opt.out_dir).c_str());
      return 128 + sig;
    }
    if (!opt.quiet) {
      std::fprintf(stderr, "wrote %s/run.h5 and %s/summary.json\n", opt.out_dir.c_str(), opt.out_dir.c_str());
      say_summary(opt.out_dir);
    }
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "densus: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densus: %s\n", e.what());
    return 1;
  }
}
