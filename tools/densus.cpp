// densus: run or check a scene (design.md, "Command line").
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ecs/h5.hpp"
#include "ecs/scene.hpp"
#include "ecs/simulation.hpp"
#include "ecs/snapshot.hpp"

using namespace densus;

namespace {

int usage(const char* why) {
  if (why) std::fprintf(stderr, "densus: %s\n", why);
  std::fprintf(stderr,
               "usage: densus run SCENE.toml [--out DIR] [--threads N] [--set section.key=value ...] [--quiet]\n"
               "       densus run --restart RUN.h5 [--out DIR] [--threads N] [--set ...]\n"
               "       densus check SCENE.toml [--set ...]\n"
               "       densus schema        (the scene keys as a Markdown table)\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our own messages name the file and the cause
  if (argc < 2) return usage(nullptr);
  const std::string cmd = argv[1];
  if (cmd == "schema") {
    std::fputs(schema_markdown().c_str(), stdout);
    return 0;
  }
  if (cmd != "run" && cmd != "check") return usage(("unknown command '" + cmd + "'").c_str());
  std::string scene_path;
  std::vector<std::string> sets;
  RunOptions opt;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    auto value = [&](const char* what) -> std::string {
      if (k + 1 >= argc) throw SceneError(std::string(what) + " needs a value");
      return argv[++k];
    };
    try {
      if (a == "--out")
        opt.out_dir = value("--out");
      else if (a == "--threads") {
        const std::string v = value("--threads");
        char* end = nullptr;
        const long t = std::strtol(v.c_str(), &end, 10);
        if (*end || t < 1) throw SceneError("--threads " + v + ": expected a positive integer");
        opt.threads = int(t);
      } else if (a == "--set")
        sets.push_back(value("--set"));
      else if (a == "--restart")
        opt.restart = value("--restart");
      else if (a == "--quiet")
        opt.quiet = true;
      else if (!a.empty() && a[0] == '-')
        return usage(("unknown option " + a).c_str());
      else if (scene_path.empty())
        scene_path = a;
      else
        return usage(("unexpected argument " + a).c_str());
    } catch (const std::exception& e) {
      return usage(e.what());
    }
  }
  try {
    Scene scene;
    if (!opt.restart.empty()) {
      if (!scene_path.empty()) return usage("--restart takes its scene from the run file; give no SCENE");
      scene = load_scene_text(read_scene_toml(opt.restart), opt.restart + ":/parameters/scene");
    } else {
      if (scene_path.empty()) return usage("no scene file given");
      scene = load_scene_file(scene_path);
    }
    for (const auto& s : sets) scene.set(s);
    if (cmd == "check") {
      Simulation sim(scene, opt);
      sim.setup_particles();
      std::fputs(describe(sim.settings()).c_str(), stdout);
      const auto& w = sim.world();
      std::printf("box: L_x = %.6g m, L_z = %.6g m, initial H = %.6g m\n", w.box.Lx, w.box.Lz,
                  w.plates[1].y - w.plates[0].y);
      std::printf("systems: ");
      for (const auto& n : sim.schedule().names()) std::printf("%s ", n.c_str());
      std::printf("\nscene is valid\n");
      return 0;
    }
    Simulation sim(scene, opt);
    sim.run();
    if (!opt.quiet)
      std::fprintf(stderr, "wrote %s/run.h5 and %s/summary.json\n", opt.out_dir.c_str(), opt.out_dir.c_str());
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "densus: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densus: %s\n", e.what());
    return 1;
  }
}
