// The world: entity components as structure-of-arrays, the pair table and the plates.
// Kernels never see this struct whole; they take spans of the components they use.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "ecs/vec3.hpp"

namespace densus {

// Bi-periodic box: periodic in x and z with lengths Lx, Lz; y bounded by the plates.
struct Box {
  double Lx = 1, Lz = 1;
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
  Vec3 min_image(Vec3 d) const {
    d.x = image(d.x, Lx);
    d.z = image(d.z, Lz);
    return d;
  }
  Vec3 wrap(Vec3 p) const {
    p.x -= Lx * std::floor(p.x / Lx);
    p.z -= Lz * std::floor(p.z / Lz);
    return p;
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

// Pair entities with their components. Pairs are stored with i < j, sorted by (i, j).
// Every per-pair vector quantity is "on i"; j receives the opposite force.
struct Pairs {
  std::vector<uint32_t> i, j;
  std::vector<Vec3> spring;       // tangential contact force on i (incremental, objective)
  std::vector<Vec3> normal;       // unit n from i to j at the last force evaluation
  std::vector<Vec3> branch;       // l = x_j - x_i (minimum image)
  std::vector<double> gap;        // surface gap h
  std::vector<Vec3> f_contact;    // contact force on i
  std::vector<Vec3> t_contact_i;  // contact torque on i
  std::vector<Vec3> t_contact_j;  // contact torque on j
  std::vector<uint8_t> contact;   // 1 while h < eps
  // Lubrication components (sized only when a scene enables lubrication)
  std::vector<uint8_t> edge;   // 1: lubricated pair (triangulation edge, or any pair with the cut-off)
  std::vector<double> lub_fn;  // Maxwell normal force state (>0 repulsive)
  std::vector<Vec3> f_lub_normal, f_lub_shear, t_lub_i, t_lub_j;
  std::vector<double> lub_coef;  // 4 per pair
  std::vector<double> lub_rate;  // 1 per pair: largest viscous rate lambda_p
  bool lubricated = false;
  std::size_t size() const { return i.size(); }
  void resize(std::size_t n);
};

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
  void resize(std::size_t n);
};

// A plate: a plane at height y with its glued first layer moving rigidly with it.
struct Plate {
  double y = 0;
  Vec3 vel;         // plate velocity (x prescribed, y from the servo for the top plate)
  double mass = 0;  // plate plus glued particles (servo inertia)
  Vec3 force;       // force on the plate body from the free particles (last step)
};

}  // namespace densus
