// The benchmarks' packing: the N = 1000 reference cell (scenes/shear_dry.toml), confined under
// 750 Pa, tiled tx x ty x tz (the plates bound the stack), so every size is a dense sheared packing. The
// stacked tiles meet along flat wall layers that settle under the servo during the first thousands of steps
// (bench/RESULTS.md, "Neighbour build and large-N order"): the neighbour rebuilds are more frequent there.
// Shared by the whole-step (bench_step.cpp) and per-kernel (bench_kernels.cpp) benchmarks.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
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

// How the tiled packing's particles are stored: tile after tile (each tile in the reference's own order),
// along a Morton curve (kernels/reorder.hpp) on cells of one mean diameter, or shuffled at random (fixed
// seed: a prepared packing's creation order is random in space; the reorder at rebuilds is measured against it).
enum class Order { tiles, morton, shuffled };

// A scene of the packing tiled tx x ty x tz times (ty along the plates' normal), as a CSV of particles.
inline std::string tiled_scene(int tx, int ty, int tz, double inertial_number, const std::string& extra,
                               Order ord = Order::tiles) {
  const Packing& p = reference_packing();
  std::vector<Vec3> pos;
  std::vector<double> radius;
  double rmean = 0;
  for (int a = 0; a < tx; ++a)
    for (int b = 0; b < ty; ++b)
      for (int c = 0; c < tz; ++c)
        for (std::size_t k = 0; k < p.pos.size(); ++k) {
          pos.push_back({p.pos[k].x + a * p.Lx, p.pos[k].y + b * p.H, p.pos[k].z + c * p.Lz});
          radius.push_back(p.radius[k]);
          rmean += p.radius[k];
        }
  rmean /= double(radius.size());
  std::vector<uint32_t> order(pos.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = uint32_t(k);
  if (ord == Order::morton) order = morton_order(Box{tx * p.Lx, tz * p.Lz}, pos, 2 * rmean);
  if (ord == Order::shuffled) std::shuffle(order.begin(), order.end(), std::mt19937_64(12345));
  const char* tag = ord == Order::morton ? "_morton" : (ord == Order::shuffled ? "_shuffled" : "");
  // One file per process: benchmarks run at once would otherwise write one fixed name over each other.
  const std::string csv = (std::filesystem::temp_directory_path() /
                           ("densus_bench_" + std::to_string(tx) + "x" + std::to_string(ty) + "x" +
                            std::to_string(tz) + tag + "_" + std::to_string(::getpid()) + ".csv"))
                              .string();
  written_files().paths.push_back(csv);
  std::ofstream out(csv);
  out.precision(17);
  for (uint32_t k : order) out << pos[k].x << "," << pos[k].y << "," << pos[k].z << "," << radius[k] << "\n";
  char text[1024];
  std::snprintf(text, sizeof text,
                "[particles]\nfile = \"%s\"\n[box]\nlength_x = %.17g\nlength_z = %.17g\nheight = %.17g\n"
                "[prepare]\nenabled = false\n[shear]\ninertial_number = %g\n[run]\nsteps = 1\n%s",
                csv.c_str(), tx * p.Lx, tz * p.Lz, ty * p.H, inertial_number, extra.c_str());
  return text;
}

// The packing tiled n times along each axis (N = 1000 n^3).
inline std::string tiled_scene(int n, double inertial_number, const std::string& extra, bool morton = false) {
  return tiled_scene(n, n, n, inertial_number, extra, morton ? Order::morton : Order::tiles);
}

}  // namespace densus::bench
