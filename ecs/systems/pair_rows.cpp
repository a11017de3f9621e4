// The rows of the next /pairs frame, taken on the steps that end with one, at the force instant: after
// the gather (the glued spheres' holding forces need their total force) and before the plates' servo
// and the integrator change the plate velocity, the velocities and the positions. The forces of this
// step used x(t_n), v(t_n - dt/2) and the plates at t_n; so do the rows. pair_export writes them after
// the step. Row definitions: docs/pairs-format.md.
#include "ecs/schedule.hpp"
#include "kernels/stress.hpp"

namespace densus::systems {

namespace {

namespace P = key::particles;
namespace Q = key::pairs;

// The exported pair fields (pair_fields.hpp `exported`) and what the rows' velocities and torques need.
using PairRowsView = View<
    Reads<Q::list, Q::branch, Q::image_vx, Q::gap, Q::contact, Q::f_contact, Q::t_contact_i, Q::t_contact_j,
          If<lubricated, Q::lub_coef>, If<lubricated, Q::f_lub_normal>, If<lubricated, Q::f_lub_shear>,
          If<lubricated, Q::t_lub_i>, If<lubricated, Q::t_lub_j>, P::id, P::pos, P::vel, P::omega, P::radius, P::body,
          P::force, P::torque, key::walls::force, key::walls::torque, key::walls::gap, key::plates, key::clock>,
    Writes<Q::rows>>;

// Every interacting pair of the table: in contact, with an active film, or carrying any force (so
// that the rows sum to the observables, which sum over the whole table).
// The table's fields the rows read.
struct Table {
  PairListRef<const World> list;
  const std::vector<Vec3>&branch, &f_contact, &t_contact_i, &t_contact_j, &f_lub_normal, &f_lub_shear, &t_lub_i,
      &t_lub_j;
  const std::vector<double>&gap, &image_vx, &lub_coef;
  const std::vector<uint8_t>& contact;
  bool lubricated;
  std::size_t size() const { return list.size(); }
};

bool interacting(const Table& q, std::size_t k) {
  if (q.contact[k] || q.f_contact[k] != Vec3{}) return true;
  if (!q.lubricated) return false;
  return q.lub_coef[4 * k] != 0 || q.lub_coef[4 * k + 1] != 0 || q.f_lub_normal[k] != Vec3{} ||
         q.f_lub_shear[k] != Vec3{};
}

// The relative velocities of a pair from the velocities u, spins s of its spheres: v_n and the
// objective tangential velocity of docs/model.md section 3 with the levers a + h/2 (those of the shear force).
void pair_velocity(const Vec3& l, double h, double a_i, double a_j, const Vec3& u_i, const Vec3& u_j, const Vec3& s_i,
                   const Vec3& s_j, const Vec3& jump, double& v_n, Vec3& v_t) {
  const double d = norm(l);
  const Vec3 n = l / d, dv = u_j - u_i + jump, wn = cross(n, dv) / d;
  v_n = dot(dv, n);
  v_t = cross(n, (s_i - wn) * (a_i + 0.5 * h) + (s_j - wn) * (a_j + 0.5 * h));
}

// lub_vel, lub_omega: the velocities the lubrication forces used (the implicit solve's theta point), or
// the particles' own (explicit scheme, dry).
void take_rows(PairRowsView v, const Table& q, PairRows& r, std::span<const Vec3> lub_vel,
               std::span<const Vec3> lub_omega) {
  struct {
    const std::vector<Vec3>&pos, &vel, &omega, &force, &torque;
    const std::vector<double>& radius;
    const std::vector<int64_t>& id;
    const std::vector<uint8_t>& body;
    std::size_t size() const { return pos.size(); }
  } p{v.get<P::pos>(),    v.get<P::vel>(),    v.get<P::omega>(), v.get<P::force>(),
      v.get<P::torque>(), v.get<P::radius>(), v.get<P::id>(),    v.get<P::body>()};
  const auto& plates = v.get<key::plates>();
  const auto& wall_force = v.get<key::walls::force>();
  const auto& wall_torque = v.get<key::walls::torque>();
  const auto& wall_gap = v.get<key::walls::gap>();
  r.clear();
  r.force_time = v.get<key::clock>().time;
  r.plate_y[0] = plates[0].y;
  r.plate_y[1] = plates[1].y;
  for (std::size_t k = 0; k < q.size(); ++k) {
    if (!interacting(q, k)) continue;
    const uint32_t a = q.list.i[k], b = q.list.j[k];
    const Vec3 l = q.branch[k];
    const double h = q.gap[k];
    const Vec3 jump{q.image_vx[k], 0, 0};  // Lees-Edwards image velocity jump (0 with plates)
    r.pair.push_back(k);
    r.id_i.push_back(p.id[a]);
    r.id_j.push_back(p.id[b]);
    r.body.push_back(p.body[a]);
    r.position_i.push_back(p.pos[a]);
    r.normal.push_back(l / norm(l));
    double vn, vn_lub;
    Vec3 vt, vt_lub;
    pair_velocity(l, h, p.radius[a], p.radius[b], p.vel[a], p.vel[b], p.omega[a], p.omega[b], jump, vn, vt);
    pair_velocity(l, h, p.radius[a], p.radius[b], lub_vel[a], lub_vel[b], lub_omega[a], lub_omega[b], jump, vn_lub,
                  vt_lub);
    r.v_n.push_back(vn);
    r.v_t.push_back(vt);
    r.v_n_lub.push_back(vn_lub);
    r.v_t_lub.push_back(vt_lub);
    r.torque_i.push_back(q.t_contact_i[k] + (q.lubricated ? q.t_lub_i[k] : Vec3{}));
    r.torque_j.push_back(q.t_contact_j[k] + (q.lubricated ? q.t_lub_j[k] : Vec3{}));
  }
  // Plate rows, in particle order as kernels/stress.cpp plate_virial sums them: a free sphere's plane
  // contacts (bottom, then top), a glued sphere's holding force.
  auto plate_row = [&](std::size_t k, int side, const Vec3& f, const Vec3& f_ln, const Vec3& f_ls, const Vec3& torque) {
    const Vec3 n = side == 0 ? Vec3{0, -1, 0} : Vec3{0, 1, 0};  // from the sphere to the plate
    auto slip = [&](const Vec3& u, const Vec3& s) {
      const Vec3 d = plates[side].vel - u - cross(s, n) * (p.radius[k] + wall_gap[side][k]);
      return d - n * dot(d, n);
    };
    r.id_i.push_back(p.id[k]);
    r.id_j.push_back(side == 0 ? bottom_plate_id : top_plate_id);
    r.body.push_back(p.body[k]);
    r.position_i.push_back(p.pos[k]);
    r.normal.push_back(n);
    r.v_n.push_back(dot(plates[side].vel - p.vel[k], n));
    r.v_t.push_back(slip(p.vel[k], p.omega[k]));
    r.v_n_lub.push_back(dot(plates[side].vel - lub_vel[k], n));
    r.v_t_lub.push_back(slip(lub_vel[k], lub_omega[k]));
    r.torque_i.push_back(torque);
    r.torque_j.push_back({});
    r.plate_branch.push_back({0, plates[side].y - p.pos[k].y, 0});
    r.plate_gap.push_back(wall_gap[side][k]);
    r.plate_f_contact.push_back(f);
    r.plate_f_lub_normal.push_back(f_ln);
    r.plate_f_lub_shear.push_back(f_ls);
  };
  // The lubrication load on each glued sphere (kernels/stress.hpp, as the observables split it).
  std::vector<Vec3> ln, ls;
  if (q.lubricated) {
    ln = glued_pair_load(q.list.i, q.list.j, p.body, q.f_lub_normal);
    ls = glued_pair_load(q.list.i, q.list.j, p.body, q.f_lub_shear);
  }
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.body[k] == uint8_t(Body::free)) {
      for (int side = 0; side < 2; ++side)
        if (wall_force[side][k] != Vec3{}) plate_row(k, side, wall_force[side][k], {}, {}, wall_torque[side][k]);
    } else {
      // The plate holds a glued sphere against everything else on it: the holding force -F_k, split by
      // what it holds. The share against the lubrication forces of its partners (-L_k) is lubrication,
      // the rest (contacts, fluid) contact, as the observables count them (docs/choices.md "Stress").
      const Vec3 n_load = ln.empty() ? Vec3{} : ln[k], s_load = ls.empty() ? Vec3{} : ls[k];
      plate_row(k, p.body[k] - 1, -(p.force[k] - n_load - s_load), n_load * -1.0, s_load * -1.0, -p.torque[k]);
    }
  }
  r.ready = true;
}

void run(PairRowsView v, Step& c) {
  const auto& vel = v.get<P::vel>();
  const bool lub = c.settings.lubrication;
  const Table q{v.get<Q::list>(),        v.get<Q::branch>(),
                v.get<Q::f_contact>(),   v.get<Q::t_contact_i>(),
                v.get<Q::t_contact_j>(), v.get<Q::f_lub_normal>(),
                v.get<Q::f_lub_shear>(), v.get<Q::t_lub_i>(),
                v.get<Q::t_lub_j>(),     v.get<Q::gap>(),
                v.get<Q::image_vx>(),    v.get<Q::lub_coef>(),
                v.get<Q::contact>(),     lub};
  const bool mid = lub && c.settings.lub.implicit && c.work.lub.z_v.size() == vel.size();
  take_rows(v, q, v.get<Q::rows>(), mid ? std::span<const Vec3>(c.work.lub.z_v) : std::span<const Vec3>(vel),
            mid ? std::span<const Vec3>(c.work.lub.z_w) : std::span<const Vec3>(v.get<P::omega>()));
}

}  // namespace

extern const System pair_rows = make_system<PairRowsView>(
    "pair_rows", [](const Settings& s) { return s.pairs_interval > 0; }, run,
    {in_shear, {&pairs_steps}, true});  // the steps that end with a /pairs frame (pair_export)

}  // namespace densus::systems
