// The world: entity components as structure-of-arrays, the pair table, the plates and the run state.
// Kernels never see World whole; they take spans of the components they use (systems pass them).
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ecs/pair_fields.hpp"
#include "ecs/pair_rows.hpp"
#include "ecs/run_warnings.hpp"
#include "ecs/vec3.hpp"
#include "kernels/lubrication_work.hpp"

namespace densus {

// The cell: periodic in x and z with lengths Lx, Lz; y bounded by the plates, or, in the Lees-Edwards
// mode (Ly > 0, shear.boundary = "lees_edwards"), periodic in y too with sheared images: the image of the
// cell at +Ly is shifted by le_offset along x and moves at +le_speed along x (Lees & Edwards, J. Phys. C 5
// (1972) 1921; Allen & Tildesley, Computer Simulation of Liquids, 2nd ed. 2017, chapter 11 (shear flow), the
// "sliding brick" boundaries; LAMMPS fix deform with remap v). Positions and velocities are lab-frame: a
// sphere leaving through y = Ly re-enters at y = 0 shifted by -le_offset with its x velocity lowered by
// le_speed.
struct Box {
  double Lx = 1, Lz = 1;
  double Ly = 0;         // > 0: Lees-Edwards (periodic in y); 0: plates bound y
  double le_offset = 0;  // x shift of the image at +Ly, in [0, Lx): gammadot Ly t mod Lx
  double le_speed = 0;   // x velocity of the image at +Ly relative to the cell: V = gammadot Ly
  bool sheared() const { return Ly > 0; }
  // Differences of wrapped positions lie in (-L, L): one conditional shift, no division (the general
  // case, for arbitrary vectors, falls back to rounding).
  static double image(double d, double L) {
    if (d > 0.5 * L) {
      d -= L;
      if (d > 0.5 * L) d -= L * std::nearbyint(d / L);
    } else if (d < -0.5 * L) {
      d += L;
      if (d < -0.5 * L) d -= L * std::nearbyint(d / L);
    }
    return d;
  }
  // Lees-Edwards: the number of y periods k taken off a raw difference d = x_j - x_i; the image used is
  // x_j - k (le_offset, Ly, 0), moving at v_j - k le_speed x (0 without Lees-Edwards).
  int y_periods(double dy) const { return sheared() ? int(std::nearbyint(dy / Ly)) : 0; }
  // Minimum image of a raw difference d = x_j - x_i (the y images first, their x shift, then x and z).
  Vec3 min_image(Vec3 d) const {
    if (sheared()) {
      const double k = std::nearbyint(d.y / Ly);
      d.y -= k * Ly;
      d.x -= k * le_offset;
    }
    d.x = image(d.x, Lx);
    d.z = image(d.z, Lz);
    return d;
  }
  // x velocity to add to v_j - v_i for the image min_image chose (raw difference d): -k le_speed.
  double image_vx(const Vec3& d) const { return -y_periods(d.y) * le_speed; }
  Vec3 wrap(Vec3 p) const {
    if (sheared()) {
      const double k = std::floor(p.y / Ly);
      p.y -= k * Ly;
      p.x -= k * le_offset;
    }
    p.x -= Lx * std::floor(p.x / Lx);
    p.z -= Lz * std::floor(p.z / Lz);
    return p;
  }
  // Wrap a moving sphere (Lees-Edwards): position into the cell and its x velocity with the image it
  // came from (remap v).
  void wrap_sheared(Vec3& p, Vec3& v) const {
    const double k = std::floor(p.y / Ly);
    if (k != 0) {
      p.y -= k * Ly;
      p.x -= k * le_offset;
      v.x -= k * le_speed;
    }
    p.x -= Lx * std::floor(p.x / Lx);
    p.z -= Lz * std::floor(p.z / Lz);
  }
};

enum class Body : uint8_t { free = 0, bottom = 1, top = 2 };

// Particle components, one contiguous array per field.
struct Particles {
  std::vector<Vec3> pos, vel, omega, force, torque;
  std::vector<double> radius, mass, inertia;
  std::vector<int64_t> id;
  std::vector<uint8_t> body;  // Body: free or glued to a plate
  std::size_t size() const { return pos.size(); }
  void resize(std::size_t n);
  void add(const Vec3& p, double r, double density, int64_t ident);
};

// Pair entities with their components, one vector per field of ecs/pair_fields.hpp (i, j besides).
struct PairFieldInfo {
  const char* name;
  int width;  // values per pair
  bool keep, exported, restart, lub_only;
  const char* doc;
};

struct Pairs {
  std::vector<uint32_t> i, j;
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) std::vector<T> name;
  DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  bool lubricated = false;  // the lub_only fields are sized
  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
  // f(info, vector) for every field of the table, in its order.
  template <class F>
  void for_each_field(F&& f) {
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) \
  f(PairFieldInfo{#name, width, keep, exported, restart, lub_only, doc}, name);
    DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  }
  // f(info, a.field, b.field) for every field: two tables side by side (the rebuild merge).
  template <class F>
  static void zip_fields(Pairs& a, const Pairs& b, F&& f) {
#define DENSUS_X(name, T, width, keep, exported, restart, lub_only, doc) \
  f(PairFieldInfo{#name, width, keep, exported, restart, lub_only, doc}, a.name, b.name);
    DENSUS_PAIR_FIELDS(DENSUS_X)
#undef DENSUS_X
  }
  template <class F>
  void for_each_field(F&& f) const {
    const_cast<Pairs*>(this)->for_each_field([&](const PairFieldInfo& info, const auto& v) { f(info, v); });
  }
};

// The table as data (names and flags), for the schedule and `densus check`.
const std::vector<PairFieldInfo>& pair_fields();

// Replace the pair set by the new sorted candidate list (i < j), carrying the state of every pair
// that persists (springs, normals, lubrication state) so a rebuild never makes a force jump.
void rebuild_pairs(Pairs& pairs, std::vector<uint32_t>&& ni, std::vector<uint32_t>&& nj);

// Sorted union of two sorted pair lists (i, j) in place in (ai, aj); flag[p] = 1 where the pair is in b.
void merge_pair_lists(std::vector<uint32_t>& ai, std::vector<uint32_t>& aj, std::span<const uint32_t> bi,
                      std::span<const uint32_t> bj, std::vector<uint8_t>& flag);

// CSR index from particle to its pairs: pairs of particle k are entries[offsets[k] .. offsets[k+1]),
// each a pair index; the sign (+1 when k is the pair's i) follows from comparing ids.
struct PairIndex {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> entries;
  void build(std::span<const uint32_t> pi, std::span<const uint32_t> pj, std::size_t n_particles);
};

// Per-particle contact state against the two plate planes (index 0 bottom, 1 top).
struct WallContacts {
  std::vector<Vec3> spring[2];
  std::vector<Vec3> force[2];   // force on the particle from plate w
  std::vector<Vec3> torque[2];  // its torque on the particle
  std::vector<double> gap[2];
  std::vector<double> slip[2];  // Coulomb slip dissipation of this step (kernels/contact.hpp), 0 out of contact
  void resize(std::size_t n);
};

// A plate: a plane at height y with its glued first layer moving rigidly with it.
struct Plate {
  double y = 0;
  Vec3 vel;         // plate velocity (x prescribed, y from the servo for the top plate)
  double mass = 0;  // plate plus glued particles (servo inertia)
  Vec3 force;       // force on the plate body from the free particles (last step)
};

enum class Phase : int { prepare = 0, shear = 1 };

// Time series recorded by the observe system (and restored by a restart).
struct Observables {
  std::vector<int64_t> step;
  std::vector<double> time;
  std::map<std::string, std::vector<double>> values;
  const std::vector<double>& operator[](const std::string& n) const { return values.at(n); }
};

class PoreFlow;       // flow/pore_flow.hpp
class Triangulation;  // flow/triangulation.hpp

// DEM-PFV coupling state (fluid.coupling): the pore network of the kept triangulation and what the systems
// read of it. The network is rebuilt with the neighbours in the shear phase (ecs/neighbour_rebuild.cpp).
struct Fluid {
  std::shared_ptr<PoreFlow> flow;        // null until the first build (and after a restart until rebuilt)
  std::vector<Vec3> force;               // particles.f_fluid: fluid force on each particle (last solve)
  Vec3 plate_force[2];                   // fluid force on the plate planes (bottom, top), last solve
  std::vector<double> pressure, volume;  // per pore at the last solve (copies for the snapshot frames)
  std::vector<int32_t> pore_vertices;    // 4 per pore: particle index, -1 bottom plate, -2 top plate
  std::vector<Vec3> build_pos;           // positions of the last network build (restart: same network)
  double build_y[2] = {0, 0};            // plate heights of the last build
  // A network being built (fluid.rebuild_lag): its inputs and the step at which it replaces the current one
  // (next_step -1: none). Saved in the restart, so a continued run adopts the same network at the same step.
  std::vector<Vec3> next_pos;
  double next_y[2] = {0, 0};
  int64_t next_step = -1;
  // Factorisations accepted only with a diagonal shift (flow/pressure_solver.hpp): how many, the largest
  // shift relative to the matrix's largest diagonal, and the shear step of the first.
  int64_t fallback_factorisations = 0;
  double worst_relative_shift = 0;
  int64_t first_fallback_step = -1;
  int64_t builds = 0;                    // network builds in the shear phase
  double builds_from_strain = 0;         // strain at which `builds` started counting (a restart counts anew)
  // Explicit-coupling stiffness of the last build: max over free spheres of dt |u|^2 / (m sum K) summed over
  // the sphere's pores (the drag rate of a pore closed but for its throats); above ~1 the step is unstable.
  double max_dt_D = 0;
  double seconds_triangulation = 0, seconds_network = 0, seconds_factorisation = 0, seconds_solve = 0,
         seconds_forces = 0;
  double seconds_wait = 0;  // the step waiting for a lagged build still running at its adoption step
};

// Energy budget of the shear phase (ecs/systems/energy.cpp, kernels/energy.hpp): what the plates put in and
// the contacts and films dissipated since the first shear step, against the change of kinetic + elastic energy.
struct EnergyBudget {
  // 0 before the shear phase, 1 after its first step (the half-step terms of that step are stored), 2 from
  // its second step on (E_0 is the energy there; the sums run from the next step).
  int stage = 0;
  double kinetic_prev = 0;  // kinetic energy at the previous step's half-step velocities
  Vec3 plate_vel_prev[2];   // plate velocities of the previous half step (the last displacement)
  Vec3 plate_force_prev[2];  // force on the plates at the previous step
  double lub_power_pre = 0;   // this step's film power at the velocities before the integrator
  double lub_power_prev = 0;  // the previous step's film power at its mean velocities
  double energy0 = 0;         // kinetic + elastic energy at the first shear step
  double kinetic_mean = 0;    // the last step's kinetic energy, mean of its two half steps
  double work_plates = 0, dissipation_slip = 0, dissipation_lub = 0;
  std::vector<double> scratch;  // per-pair film power (no allocation in the step once sized)
  // The scalars as one array (the /restart state) and back.
  std::vector<double> save() const;
  void load(std::span<const double> v);
};

// Everything a run evolves: what a snapshot saves and the systems read and write.
struct World {
  Box box;
  Particles p;
  Pairs pairs;
  PairIndex index;
  WallContacts walls;
  Plate plates[2];
  std::vector<Vec3> ref_pos;  // positions at the last neighbour build
  Box ref_box;                // the box at the last neighbour build (Lees-Edwards: Ly and the offset)
  int64_t ref_step = 0;       // step of the last neighbour build
  double ref_strain = 0;      // strain at the last neighbour build
  std::vector<double> lub_D;  // per particle: largest viscous rate (lubrication)
  LubSolverWork lub_work;     // implicit lubrication: solver scratch and iteration counts
  Phase phase = Phase::prepare;
  int64_t step = 0;  // steps in the current phase
  int64_t prepare_steps = 0;
  double time = 0, strain = 0, dt = 0;
  double plate_speed = 0;  // V: plates move at -V/2 and +V/2 in x (shear.rate_control = "rate": reset every step)
  int64_t neighbour_builds = 0;
  int64_t triangulation_builds = 0;
  double triangulation_seconds = 0;  // wall time in the triangulation (inside the neighbours system)
  Fluid fluid;
  // The kept regular triangulation of an uncoupled lubricated run (cells, facets, vertex and ghost maps:
  // flow/triangulation.hpp), rebuilt in place at each neighbour rebuild; a coupled run keeps its own
  // inside fluid.flow, which serves the pores and the lubrication edges.
  std::shared_ptr<Triangulation> mesh;
  Observables obs;
  EnergyBudget energy;
  PairRows pair_rows;  // the next /pairs frame, taken at the force instant (ecs/systems/pair_rows.cpp)
  RunHealth health;    // run-time warnings and the largest overlap the guards saw (ecs/systems/guards.cpp)
};

}  // namespace densus
