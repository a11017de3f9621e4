// The run state's own methods (ecs/world.hpp).
#include "ecs/world.hpp"

namespace densus {

std::vector<double> EnergyBudget::save() const {
  std::vector<double> v = {double(stage), kinetic_prev,     lub_power_pre,   lub_power_prev, energy0,
                           work_plates,   dissipation_slip, dissipation_lub, kinetic_mean};
  for (int b = 0; b < 2; ++b)
    for (const Vec3& x : {plate_vel_prev[b], plate_force_prev[b]}) v.insert(v.end(), {x.x, x.y, x.z});
  return v;
}

void EnergyBudget::load(std::span<const double> v) {
  if (v.size() != 21) return;  // a restart state from before the budget existed: it starts anew
  stage = int(v[0]);
  kinetic_prev = v[1];
  lub_power_pre = v[2];
  lub_power_prev = v[3];
  energy0 = v[4];
  work_plates = v[5];
  dissipation_slip = v[6];
  dissipation_lub = v[7];
  kinetic_mean = v[8];
  for (int b = 0; b < 2; ++b) {
    const double* x = &v[9 + 6 * b];
    plate_vel_prev[b] = {x[0], x[1], x[2]};
    plate_force_prev[b] = {x[3], x[4], x[5]};
  }
}

}  // namespace densus
