#include "ecs/setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ecs/io/particle_files.hpp"
#include "ecs/neighbour_rebuild.hpp"
#include "ecs/pore_flow_build.hpp"
#include "ecs/run_error.hpp"
#include "ecs/time_step.hpp"
#include "kernels/packing.hpp"
#include "kernels/plates.hpp"
#include "kernels/stress.hpp"

namespace densus {

namespace {
// The box of a generated packing of solid volume vs: L_x from box.solid_fraction and box.aspect, L_z = L_x and
// the initial gap from particles.initial_solid_fraction, each unless the scene gives it.
void size_generated_box(const Settings& set, double vs, double& Lx, double& Lz, double& H) {
  if (Lx == 0) Lx = std::cbrt(vs / (set.box_solid_fraction * set.box_aspect));
  if (Lz == 0) Lz = Lx;
  if (H == 0) H = vs / (set.initial_solid_fraction * Lx * Lz);
}
}  // namespace

RadiusDraws draw_radii(uint64_t seed, std::size_t n, double rmin, double rmax) {
  RadiusDraws d;
  d.n = n;
  SplitMix64 rng(seed * 2 + 1);  // random_radii's stream
  for (std::size_t k = 0; k < n; ++k) {
    const double r = rmin + (rmax - rmin) * rng.uniform();
    if (k == 0 || r < d.r_min) d.r_min = r, d.id_min = int64_t(k);
    if (k == 0 || r > d.r_max) d.r_max = r, d.id_max = int64_t(k);
    d.r_sum += r;
    d.solid_volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  return d;
}

RadiusDraws setup_without_packing(const Scene& s, Settings& set, World& w) {
  const RadiusDraws d = draw_radii(uint64_t(set.seed), set.particles, set.draw_radius_min, set.draw_radius_max);
  double Lx = set.box_length_x, Lz = set.box_length_z, H = set.box_height;
  size_generated_box(set, d.solid_volume, Lx, Lz, H);
  w = World{};
  w.box = {Lx, Lz};
  if (set.lees_edwards) w.box.Ly = H;
  w.plates[0] = Plate{0, {}, 0, {}};
  w.plates[1] = Plate{H, {}, 0, {}};
  // The stand-in: the smallest and the largest sphere, then k spheres of the radius c that gives it the draw's
  // mean, (k + 2) mean = r_min + r_max + k c. k = 1 for any realistic draw; a skewed one needs more spheres for c
  // to lie within the range (k = n - 2 at most: c is then the mean of the other spheres).
  Particles stand_in;
  stand_in.add({}, d.r_min, set.density, d.id_min);
  if (d.n > 1) stand_in.add({}, d.r_max, set.density, d.id_max);
  if (d.n > 2) {
    const double mean = d.r_sum / double(d.n);
    auto radius_c = [&](std::size_t k) { return (double(k + 2) * mean - d.r_min - d.r_max) / double(k); };
    std::size_t k = 1;
    while (k < d.n - 2 && !(radius_c(k) >= d.r_min && radius_c(k) <= d.r_max)) k = std::min(d.n - 2, 2 * k);
    const double c = std::clamp(radius_c(k), d.r_min, d.r_max);
    for (std::size_t q = 0; q < k; ++q) stand_in.add({}, c, set.density, int64_t(d.n + q));  // ids no sphere has
  }
  derive_from_particles(s, stand_in, set);
  set.particles = d.n;
  w.dt = w.phase == Phase::prepare && set.prepare ? set.dt_prepare : set.dt;
  return d;
}

void setup_particles(const Scene& s, Settings& set, World& w,
                     const std::function<void(const std::string&)>& stage, const std::function<void()>& poll) {
  auto say = [&](const std::string& what) {
    if (stage) stage(what);
  };
  Particles& p = w.p;
  p = Particles{};
  const double rho = set.density;
  double Lx = set.box_length_x, Lz = set.box_length_z, H = set.box_height;
  if (set.generated) {
    const std::size_t n = set.particles;
    say("drawing " + std::to_string(n) + " radii");
    const auto radii = random_radii(uint64_t(set.seed), n, set.draw_radius_min, set.draw_radius_max);
    size_generated_box(set, solid_volume(radii), Lx, Lz, H);
    w.box = {Lx, Lz};
    say("placing " + std::to_string(n) + " spheres (random loose packing)");
    const auto pos = random_loose_packing(uint64_t(set.seed), radii, w.box, 0, H, poll);
    say("building the particle components");
    // Reserved: grown by p.add alone, the vectors would hold up to twice their size (10^7 spheres: 1.5 GB more).
    for (auto* v : {&p.pos, &p.vel, &p.omega, &p.force, &p.torque}) v->reserve(n);
    for (auto* v : {&p.radius, &p.mass, &p.inertia}) v->reserve(n);
    p.id.reserve(n);
    p.body.reserve(n);
    for (std::size_t k = 0; k < n; ++k) p.add(pos[k], radii[k], rho, int64_t(k));
    if (set.lees_edwards) w.box.Ly = H;  // the loose packing keeps clear of y = 0 and H: no overlap across
  } else {
    say("reading the explicit particles");
    const ExplicitParticles ex = explicit_particles(s);
    if (ex.has_box) {
      if (Lx == 0) Lx = ex.edges[0];
      if (H == 0) H = ex.edges[1];
      if (Lz == 0) Lz = ex.edges[2];
    }
    if (!(Lx > 0) || !(H > 0))
      throw SceneError(s.at("box.length_x") + "explicit particles need box.length_x and box.height > 0");
    if (Lz == 0) Lz = Lx;
    w.box = {Lx, Lz};
    if (set.lees_edwards) w.box.Ly = H;  // periodic in y: positions wrap into [0, H)
    const auto& rows = ex.rows;
    if (rows.empty()) throw SceneError(s.file + ": no particles given");
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto& v = rows[k].v;
      // A confined packing overlaps the plates elastically (contacts act from h < eps); more than a
      // tenth of a radius is a sphere placed across a plate.
      if (!set.lees_edwards && (v[1] - v[3] < -0.1 * v[3] || v[1] + v[3] > H + 0.1 * v[3]))
        throw SceneError(rows[k].where +
                         ": sphere crosses a plate (plates at y = 0 and y = box.height = " + std::to_string(H) + ")");
      p.add(w.box.wrap({v[0], v[1], v[2]}), v[3], rho, int64_t(k));
      if (v.size() >= 7) p.vel.back() = {v[4], v[5], v[6]};
      if (v.size() >= 10) p.omega.back() = {v[7], v[8], v[9]};
    }
  }
  w.plates[0] = Plate{0, {}, 0, {}};
  w.plates[1] = Plate{H, {}, 0, {}};
  say("sizing the plate contacts and the time step");
  w.walls.resize(p.size());
  w.ref_pos.clear();
  derive_from_particles(s, p, set);
  w.dt = w.phase == Phase::prepare && set.prepare ? set.dt_prepare : set.dt;
}

namespace {
// The confinement's rest test: the top plate's stress against its target and the mean force left on a sphere
// against the mean contact force (a ratio; infinite without contacts).
struct RestState {
  double Ty = 0, unbalanced = 0;
  long contacts = 0;
};
RestState rest_state(const World& w) {
  RestState r;
  r.Ty = w.plates[1].force.y / (w.box.Lx * w.box.Lz);
  double fsum = 0, csum = 0;
  for (const Vec3& f : w.p.force) fsum += norm(f);
  for (std::size_t q = 0; q < w.pairs.size(); ++q)
    if (w.pairs.contact[q]) {
      csum += norm(w.pairs.f_contact[q]);
      ++r.contacts;
    }
  r.unbalanced = r.contacts && csum > 0 ? (fsum / double(w.p.size())) / (csum / double(r.contacts)) : INFINITY;
  return r;
}
bool stress_reached(const Settings& set, double Ty) {
  return !(std::abs(Ty - set.normal_stress) > set.prepare_stress_tolerance * set.normal_stress);
}
}  // namespace

bool prepared(const Settings& set, const World& w) {
  const double Ty = w.plates[1].force.y / (w.box.Lx * w.box.Lz);
  if (!stress_reached(set, Ty)) return false;  // the cheap test first: the force sums only near the target
  const RestState r = rest_state(w);
  return r.contacts > 0 && r.unbalanced < set.prepare_unbalanced;
}

// Why the confinement is not at rest, in numbers (%.4g: a stress of 1e-7 Pa is not printed as 0).
std::string not_at_rest(const Settings& set, const World& w) {
  const RestState r = rest_state(w);
  char b[640];
  std::snprintf(b, sizeof b,
                "the top plate's stress T_y = %.4g Pa against the target shear.normal_stress = %.4g Pa (%swithin "
                "prepare.stress_tolerance = %.3g of it%s), unbalanced force ratio %.4g against prepare.unbalanced = "
                "%.4g (%s, %ld contacts)",
                r.Ty, set.normal_stress, stress_reached(set, r.Ty) ? "" : "not ", set.prepare_stress_tolerance,
                r.Ty == 0 ? "; 0: the plate touches no sphere at this step" : "", r.unbalanced,
                set.prepare_unbalanced, r.unbalanced < set.prepare_unbalanced ? "at rest" : "not at rest",
                r.contacts);
  return b;
}

void begin_shear(const Settings& set, World& w, RunRecord& rec) {
  double glued[2] = {0, 0};
  if (!set.lees_edwards)  // the Lees-Edwards cell has no walls to glue to
    glue_layers(w.p.pos, w.p.radius, w.p.mass, w.plates, set.contact.roughness, set.glue_gap, w.p.body, glued);
  const double H = w.plates[1].y - w.plates[0].y;
  w.plate_speed = set.shear_rate * H;
  if (set.lees_edwards) w.box.le_speed = w.plate_speed;  // the image at +L_y moves at V = gammadot L_y
  for (int k = 0; k < 2; ++k) {
    w.plates[k].mass = glued[k] + set.plate_mass;
    w.plates[k].vel = {(k == 0 ? -0.5 : 0.5) * w.plate_speed, 0, 0};
  }
  if (set.servo && !set.lees_edwards && !(w.plates[1].mass > 0))
    throw RunError("the top plate has no mass (no glued sphere and shear.plate_mass = 0): the servo cannot work");
  for (std::size_t k = 0; k < w.p.size(); ++k) {
    if (w.p.body[k] != uint8_t(Body::free)) {
      w.p.vel[k] = w.plates[w.p.body[k] - 1].vel;
      w.p.omega[k] = {};
    } else if (set.initial_profile && w.plate_speed != 0) {
      w.p.vel[k] = {w.plate_speed * ((w.p.pos[k].y - w.plates[0].y) / H - 0.5), 0, 0};
      w.p.omega[k] = {0, 0, -0.5 * set.shear_rate};
    }
  }
  w.phase = Phase::shear;
  w.dt = set.dt;
  w.prepare_steps = w.step;
  w.ref_step -= w.step;  // steps since the last neighbour build carry over into the shear count
  w.step = 0;
  w.strain = 0;
  for (auto& s : w.walls.spring) std::fill(s.begin(), s.end(), Vec3{});
  update_pore_network(set, PoreNetworkView(w), rec);                // the pores, first built now (coupled runs)
  if (meshed(set)) rebuild_neighbours(set, NeighbourView(w), rec);  // and the lubrication edges
}

int64_t confine(const Settings& set, World& w, const std::function<void()>& step,
                const std::function<void()>& progress) {
  while (true) {
    step();
    if (w.step % 100 == 0 && prepared(set, w)) return w.step;
    if (w.step >= set.prepare_max_steps)
      throw RunError("preparation did not come to rest within prepare.max_steps = " +
                     std::to_string(set.prepare_max_steps) + " steps: " + not_at_rest(set, w));
    if (progress) progress();
  }
}

}  // namespace densus
