// The rows of one /pairs frame (docs/pairs-format.md), taken at the force instant by the pair_rows
// system (before integrate moves the spheres) and written after the step by pair_export.
#pragma once
#include <cstdint>
#include <vector>

#include "ecs/components/vec3.hpp"

namespace densus {

// Plate partners in id_j: the bottom plate is -1, the top plate -2.
constexpr int64_t bottom_plate_id = -1, top_plate_id = -2;

struct PairRows {
  bool ready = false;                     // rows taken this step, not yet written
  double force_time = 0;                  // t_n: the positions of the rows; velocities are v(t_n - dt/2)
  double plate_y[2] = {};                 // plate planes at t_n (bottom, top): the plate rows' branches end there
  std::vector<std::size_t> pair;          // table index of each sphere-sphere row (the first rows)
  std::vector<int64_t> id_i, id_j, body;  // body: of sphere i (0 free, 1 glued bottom, 2 glued top)
  // v_n, v_t: with the velocities the contact forces used, v(t_n - dt/2); v_n_lub, v_t_lub: with those
  // the lubrication forces and lub_power used (the implicit solve's theta point; the same when explicit)
  std::vector<Vec3> position_i, normal, v_t, v_t_lub, torque_i, torque_j;
  std::vector<double> v_n, v_n_lub;
  // Plate rows (after the sphere-sphere rows): the values of the exported table fields they carry
  // (the other exported fields are 0 on plate rows).
  std::vector<Vec3> plate_branch, plate_f_contact, plate_f_lub_normal, plate_f_lub_shear;
  std::vector<double> plate_gap;
  std::size_t size() const { return id_i.size(); }
  void clear();
};

inline void PairRows::clear() {
  ready = false;
  pair.clear();
  for (auto* v : {&id_i, &id_j, &body}) v->clear();
  for (auto* v : {&position_i, &normal, &v_t, &v_t_lub, &torque_i, &torque_j, &plate_branch, &plate_f_contact,
                  &plate_f_lub_normal, &plate_f_lub_shear})
    v->clear();
  v_n.clear();
  v_n_lub.clear();
  plate_gap.clear();
}

}  // namespace densus
