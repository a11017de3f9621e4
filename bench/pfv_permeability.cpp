// Permeability of a packing's pore network under an imposed pressure drop (docs/pore_flow.md section 7, the
// DEM-PFV-check protocol): p = 1 on the bottom plate, 0 on the top, particles at rest, k = eta Q H / (A dp),
// for each conductance floor (fluid.conductance_floor: 1e-2, 1e-4 and 0 of the median), against
// Kozeny-Carman k = d^2 n^3 / (180 (1 - n)^2) (d the Sauter diameter, n the porosity between the plates).
// Usage: densus_permeability [--throats FILE] SCENE.toml [section.key=value ...]   (e.g. particles.file=run.h5
// prepare.enabled=false); prints one line per floor, the last "k ..." line is the scene's own floor.
// --throats FILE: one CSV row per throat at the scene's floor (bench/peers/permeability.sh compares them with
// YADE's, throat by throat): the particle ids of both pores' slots (-1 bottom plate, -2 top plate), fluid
// area, hydraulic radius, length, conductance.
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "flow/pore_flow.hpp"

using namespace densus;

namespace {
void write_throats(const char* path, const PoreNetwork& net) {
  std::FILE* f = std::fopen(path, "w");
  if (!f) throw std::runtime_error(std::string("cannot write ") + path);
  std::fprintf(f, "a0,a1,a2,a3,b0,b1,b2,b3,fluid_area,hydraulic_radius,length,conductance\n");
  for (std::size_t t = 0; t < net.conductance.size(); ++t) {
    for (const int32_t pore : {net.throat_a[t], net.throat_b[t]})
      for (const int32_t s : net.source[std::size_t(pore)]) std::fprintf(f, "%d,", s);
    std::fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", net.fluid_area[t], net.hydraulic_radius[t], net.length[t],
                 net.conductance[t]);
  }
  if (std::fclose(f) != 0) throw std::runtime_error(std::string("cannot write ") + path);
}
}  // namespace

int main(int argc, char** argv) {
  int first = 1;
  const char* throats = nullptr;
  if (argc > 2 && std::string(argv[1]) == "--throats") {
    throats = argv[2];
    first = 3;
  }
  if (argc <= first) {
    std::fprintf(stderr, "usage: densus_permeability [--throats FILE] SCENE.toml [section.key=value ...]\n");
    return 2;
  }
  try {
    Scene scene = load_scene_file(argv[first]);
    for (int a = first + 1; a < argc; ++a) scene.set(argv[a]);
    Simulation sim(std::move(scene), RunOptions{});
    sim.setup_particles();
    const World& w = sim.world();
    const Settings& set = sim.settings();
    const double H = w.plates[1].y - w.plates[0].y, A = w.box.Lx * w.box.Lz;
    double vs = 0, r2 = 0, r3 = 0;
    for (double r : w.p.radius) vs += 4.0 / 3.0 * M_PI * r * r * r, r2 += r * r, r3 += r * r * r;
    const double n = 1 - vs / (A * H), d = 2 * r3 / r2;
    const double k_kc = d * d * n * n * n / (180 * (1 - n) * (1 - n));
    const std::vector<Vec3> rest(w.p.size());
    const Vec3 plate_rest[2] = {};
    std::printf("N = %zu, H = %.6g m, porosity %.4f, Sauter d = %.6g m, alpha = %g, k_KC = %.6g m^2\n", w.p.size(), H,
                n, d, set.flow.alpha, k_kc);
    for (double floor : {1e-2, 1e-4, 0.0, set.flow.clamp_lo}) {
      FlowParams fp = set.flow;
      fp.viscosity = set.viscosity > 0 ? set.viscosity : 1.0;
      fp.clamp_lo = floor;
      fp.bc[0] = {true, 1.0};
      fp.bc[1] = {true, 0.0};
      fp.gradient = {};
      PoreFlow f;
      f.rebuild(w.box, w.p.pos, w.p.radius, w.plates[0].y, w.plates[1].y, fp);
      f.solve(w.p.pos, rest, w.plates[0].y, w.plates[1].y, plate_rest);
      const double q_top = f.plate_flux(1), q_bottom = f.plate_flux(0);
      const double k = fp.viscosity * q_top * H / (A * 1.0);
      std::printf(
          "%s floor %g: k = %.6g m^2, k / (alpha k_KC) = %.4f, clamped low %zu of %zu throats, "
          "(Q_in + Q_out) / Q = %.1e\n",
          floor == set.flow.clamp_lo ? "k scene" : "k", floor, k, k / (fp.alpha * k_kc), f.report().network.clamped_low,
          f.report().throats, (q_top + q_bottom) / q_top);
      if (throats && floor == set.flow.clamp_lo) write_throats(throats, f.network());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densus_permeability: %s\n", e.what());
    return 1;
  }
}
