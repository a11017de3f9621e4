// Permeability of a packing's pore network under an imposed pressure drop (docs/pore_flow.md section 7, the
// DEM-PFV-check protocol): p = 1 on the bottom plate, 0 on the top, particles at rest, k = eta Q H / (A dp),
// for each conductance floor (fluid.conductance_floor: 1e-2, 1e-4 and 0 of the median), against
// Kozeny-Carman k = d^2 n^3 / (180 (1 - n)^2) (d the Sauter diameter, n the porosity between the plates).
// Usage: densus_permeability SCENE.toml [section.key=value ...]   (e.g. particles.file=run.h5
// prepare.enabled=false); prints one line per floor, the last "k ..." line is the scene's own floor.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/simulation.hpp"
#include "flow/pore_flow.hpp"

using namespace densus;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: densus_permeability SCENE.toml [section.key=value ...]\n");
    return 2;
  }
  try {
    Scene scene = load_scene_file(argv[1]);
    for (int a = 2; a < argc; ++a) scene.set(argv[a]);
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
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "densus_permeability: %s\n", e.what());
    return 1;
  }
}
