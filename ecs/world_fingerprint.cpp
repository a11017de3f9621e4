#include "ecs/world_fingerprint.hpp"

#include <cstring>
#include <type_traits>
#include <vector>

#include "flow/pore_flow.hpp"
#include "flow/triangulation.hpp"

namespace densus {
namespace {
// FNV-1a over 64-bit words (the tail bytewise): a change of any bit changes the hash but by chance.
struct Hash {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    std::size_t k = 0;
    for (; k + 8 <= n; k += 8) {
      uint64_t w;
      std::memcpy(&w, b + k, 8);
      h = (h ^ w) * 1099511628211ull;
    }
    for (; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  }
  template <class T>
  Hash& add(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes(&v, sizeof v);
    return *this;
  }
  template <class T>
  Hash& add(const std::vector<T>& v) {
    add(v.size());
    if constexpr (std::is_same_v<T, bool>) {
      for (bool x : v) add(x);
    } else {
      bytes(v.data(), v.size() * sizeof(T));
    }
    return *this;
  }
};
}  // namespace

std::map<std::string, uint64_t> component_fingerprints(const World& w) {
  std::map<std::string, uint64_t> out;
  auto put = [&](const std::string& name, const Hash& h) { out[name] = h.h; };
  w.p.for_each_field([&](const ParticleFieldInfo& f, const auto& v) { put(std::string("particles.") + f.name, Hash().add(v)); });
  w.pairs.for_each_field([&](const PairFieldInfo& f, const auto& v) { put(std::string("pairs.") + f.name, Hash().add(v)); });
  put("pairs.list", Hash().add(w.pairs.i).add(w.pairs.j));
  put("pairs.index", Hash().add(w.index.offsets).add(w.index.entries));
  const PairRows& r = w.pair_rows;
  Hash rows;
  rows.add(r.ready).add(r.force_time).add(r.plate_y).add(r.pair).add(r.id_i).add(r.id_j).add(r.body);
  for (const auto* v : {&r.position_i, &r.normal, &r.v_t, &r.v_t_lub, &r.torque_i, &r.torque_j, &r.plate_branch,
                        &r.plate_f_contact, &r.plate_f_lub_normal, &r.plate_f_lub_shear})
    rows.add(*v);
  rows.add(r.v_n).add(r.v_n_lub).add(r.plate_gap);
  put("pairs.rows", rows);
  Hash spring, force, torque, gap, slip;
  for (int s = 0; s < 2; ++s) {
    spring.add(w.walls.spring[s]);
    force.add(w.walls.force[s]);
    torque.add(w.walls.torque[s]);
    gap.add(w.walls.gap[s]);
    slip.add(w.walls.slip[s]);
  }
  put("walls.spring", spring);
  put("walls.force", force);
  put("walls.torque", torque);
  put("walls.gap", gap);
  put("walls.slip", slip);
  put("plates", Hash().add(w.plates));
  put("box", Hash().add(w.box.Lx).add(w.box.Lz));
  put("box.lees_edwards", Hash().add(w.box.Ly).add(w.box.le_offset).add(w.box.le_speed));
  put("clock", Hash().add(w.phase).add(w.step).add(w.prepare_steps).add(w.time).add(w.strain).add(w.dt).add(w.plate_speed));
  put("neighbours.reference", Hash().add(w.ref_pos).add(w.ref_box).add(w.ref_step).add(w.ref_strain).add(w.neighbour_builds));
  Hash mesh;  // rebuilt in place: its contents, not only the pointer
  mesh.add(w.mesh.get());
  if (w.mesh) mesh.add(w.mesh->mesh().vertex_particle).add(w.mesh->mesh().vertex_pos).add(w.mesh->mesh().cell_vertex);
  put("neighbours.mesh", mesh);
  put("particles.lub_rate", Hash().add(w.lub_rate));
  const Fluid& f = w.fluid;
  put("particles.f_fluid", Hash().add(f.force));
  put("fluid.plate_force", Hash().add(f.plate_force));
  put("fluid.pressure", Hash().add(f.pressure));
  put("fluid.volume", Hash().add(f.volume));
  put("fluid.mesh_action", Hash().add(f.action));
  put("fluid.network", Hash().add(f.flow.get()).add(f.flow ? f.flow->report().solver.factor_nonzeros : 0.0)
                           .add(f.build_pos).add(f.build_y).add(f.pore_vertices).add(f.max_dt_D)
                           .add(f.build_order));
  put("fluid.next_network", Hash().add(f.next_pos).add(f.next_y).add(f.next_step));
  const EnergyBudget& e = w.energy;
  put("energy", Hash().add(e.stage).add(e.kinetic_prev).add(e.plate_vel_prev).add(e.plate_force_prev)
                    .add(e.lub_power_pre).add(e.lub_power_prev).add(e.energy0).add(e.kinetic_mean)
                    .add(e.work_plates).add(e.dissipation_slip).add(e.dissipation_lub));
  Hash obs;
  obs.add(w.obs.step).add(w.obs.time);
  for (const auto& [k, v] : w.obs.values) obs.bytes(k.data(), k.size()), obs.add(v);
  put("observables", obs);
  Hash health;
  health.add(w.health.warnings.size()).add(w.health.said).add(w.health.overlap_max.step).add(w.health.overlap_max.value);
  put("health", health);
  return out;
}

}  // namespace densus
