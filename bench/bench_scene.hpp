// The benchmarks' packing: the N = 1000 reference cell (scenes/shear_dry.toml), confined under
// 750 Pa, tiled n x n x n (the plates bound the stack), so every size is a dense sheared packing.
// Shared by the whole-step (bench_step.cpp) and per-kernel (bench_kernels.cpp) benchmarks.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "kernels/reorder.hpp"

namespace densus::bench {

struct Packing {
  std::vector<Vec3> pos;
  std::vector<double> radius;
  double Lx = 0, Lz = 0, H = 0;
};

inline const Packing& reference_packing() {
  static Packing pk = [] {
    Scene s = load_scene_file(std::string(DENSUS_SOURCE_DIR) + "/scenes/shear_dry.toml");
    s.set("run.steps=0");
    Simulation sim(s, RunOptions{});
    sim.setup_particles();
    sim.confine();  // capped by prepare.max_steps
    const World& w = sim.world();
    Packing p;
    p.pos = w.p.pos;
    p.radius = w.p.radius;
    p.Lx = w.box.Lx;
    p.Lz = w.box.Lz;
    p.H = w.plates[1].y - w.plates[0].y;
    return p;
  }();
  return pk;
}

// The packing files this process wrote, removed when it exits (one per process id and tiling).
struct WrittenFiles {
  std::vector<std::string> paths;
  ~WrittenFiles() {
    std::error_code ignored;
    for (const std::string& p : paths) std::filesystem::remove(p, ignored);
  }
};
inline WrittenFiles& written_files() {
  static WrittenFiles w;
  return w;
}

// A scene of the packing tiled n times along each axis, as a CSV of particles: in tile order (each
// tile in the reference's own order), or sorted along a Morton curve (kernels/reorder.hpp) on cells
// of one mean diameter when `morton` is set.
inline std::string tiled_scene(int n, double inertial_number, const std::string& extra, bool morton = false) {
  const Packing& p = reference_packing();
  std::vector<Vec3> pos;
  std::vector<double> radius;
  double rmean = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c)
        for (std::size_t k = 0; k < p.pos.size(); ++k) {
          pos.push_back({p.pos[k].x + a * p.Lx, p.pos[k].y + b * p.H, p.pos[k].z + c * p.Lz});
          radius.push_back(p.radius[k]);
          rmean += p.radius[k];
        }
  rmean /= double(radius.size());
  std::vector<uint32_t> order(pos.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = uint32_t(k);
  if (morton) order = morton_order(Box{n * p.Lx, n * p.Lz}, pos, 2 * rmean);
  // One file per process: benchmarks run at once by several sessions wrote one fixed name under each other.
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("densus_bench_" + std::to_string(n) + (morton ? "_morton" : "") + "_" +
                            std::to_string(::getpid()) + ".csv"))
                              .string();
  written_files().paths.push_back(csv);
  std::ofstream out(csv);
  out.precision(17);
  for (uint32_t k : order) out << pos[k].x << "," << pos[k].y << "," << pos[k].z << "," << radius[k] << "\n";
  char text[1024];
  std::snprintf(text, sizeof text,
                "[particles]\nfile = \"%s\"\n[box]\nlength_x = %.17g\nlength_z = %.17g\nheight = %.17g\n"
                "[prepare]\nenabled = false\n[shear]\ninertial_number = %g\n[run]\nsteps = 1\n%s",
                csv.c_str(), n * p.Lx, n * p.Lz, n * p.H, inertial_number, extra.c_str());
  return text;
}

}  // namespace densus::bench
