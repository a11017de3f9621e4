// densus: run or check a scene (design.md, "Command line"). CLI11 parses the command line.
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
#include "ecs/simulation.hpp"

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

int check(const Scene& scene, const RunOptions& opt) {
  if (!opt.restart.empty()) {  // what the restart would change (refused keys and passed strains throw here)
    const RestartPlan plan = plan_restart(opt.restart, scene);
    std::printf("restart: %s at %s step %lld (strain %.6g)\n", plan.point.files.run.c_str(),
                plan.point.phase == Phase::shear ? "shear" : "preparation", (long long)plan.point.step,
                plan.point.strain);
    if (plan.physics_changed())
      std::printf("restart: the physics changes: %s (the averages start at the restart at the earliest)\n",
                  plan.list(RestartKind::physics).c_str());
    if (const std::string run = plan.list(RestartKind::run); !run.empty())
      std::printf("restart: also changed: %s\n", run.c_str());
    check_averaging_window(scene, derive_settings(scene));
  }
  Simulation sim(scene, opt);
  sim.setup_particles();
  std::fputs(describe(sim.settings()).c_str(), stdout);
  const auto& w = sim.world();
  std::printf("box: L_x = %.6g m, L_z = %.6g m, initial H = %.6g m\n", w.box.Lx, w.box.Lz,
              w.plates[1].y - w.plates[0].y);
  std::printf("systems: ");
  for (const auto& n : sim.schedule().names()) std::printf("%s ", n.c_str());
  std::printf("\n%s", sim.schedule().describe(sim.settings()).c_str());
  std::printf("scene is valid\n");
  return 0;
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
  bool overwrite = false;
  run->add_flag("--overwrite", overwrite, "replace the run already in --out (refused without it)");

  auto* chk = app.add_subcommand("check", "validate a scene and print what it derives (N, dt, schedule)");
  chk->add_option("scene", check_path, "scene file (TOML)");
  chk->add_option("--set", check_sets, "override a scene value, section.key=value (repeatable)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  chk->add_option("--restart", check_opt.restart, "check the scene stored in a run.h5");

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
    if (chk->parsed()) return check(resolve_scene(check_path, check_opt, check_sets), check_opt);
    refuse_to_replace(opt, overwrite);
    Scene scene = resolve_scene(scene_path, opt, sets);
    if (run->count("--threads") && opt.threads == 0) scene.set("run.threads=0");  // measured, as run.threads = 0
    opt.catch_signals = true;
    Simulation sim(scene, opt);
    sim.run();
    if (const int sig = sim.interrupted()) {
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
