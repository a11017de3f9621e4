#include "ecs/snapshot.hpp"

#include <algorithm>
#include <cstdio>

#include "ecs/simulation.hpp"

namespace densus {
namespace {

void attr_ints(hid_t obj, const std::string& name, const std::vector<int>& v) {
  const hsize_t n = v.size();
  h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  h5::Handle a(H5Acreate2(obj, name.c_str(), H5T_NATIVE_INT, space.id(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(a.id(), H5T_NATIVE_INT, v.data());
}

const double* flat(const std::vector<Vec3>& v) { return v.empty() ? nullptr : &v[0].x; }

void write_vec3(hid_t g, const std::string& name, const std::vector<Vec3>& v) {
  std::vector<double> buf(v.size() * 3);
  for (std::size_t k = 0; k < v.size(); ++k) {
    buf[3 * k] = v[k].x;
    buf[3 * k + 1] = v[k].y;
    buf[3 * k + 2] = v[k].z;
  }
  h5::write(g, name, {hsize_t(v.size()), 3}, buf.data());
}

std::vector<Vec3> read_vec3(hid_t g, const std::string& name) {
  const auto d = h5::read_double(g, name);
  std::vector<Vec3> v(d.size() / 3);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = {d[3 * k], d[3 * k + 1], d[3 * k + 2]};
  return v;
}

template <class T>
void write_ints(hid_t g, const std::string& name, const std::vector<T>& v) {
  std::vector<int64_t> buf(v.begin(), v.end());
  h5::write(g, name, {hsize_t(v.size())}, buf.data());
}

template <class T>
std::vector<T> read_ints(hid_t g, const std::string& name) {
  const auto d = h5::read_int(g, name);
  return std::vector<T>(d.begin(), d.end());
}

}  // namespace

RunFile::RunFile(const std::string& path, const std::string& scene_toml, const std::string& scene_name) : path_(path) {
  file_ = h5::create_file(path);
  {
    auto h = h5::group(file_.id(), "/h5md");
    attr_ints(h.id(), "version", {1, 1});
    auto author = h5::group(h.id(), "author");
    h5::attr(author.id(), "name", std::string("densus user"));
    auto creator = h5::group(h.id(), "creator");
    h5::attr(creator.id(), "name", std::string("densus"));
    h5::attr(creator.id(), "version", std::string("0.1"));
  }
  auto par = h5::group(file_.id(), "/parameters");
  h5::attr(par.id(), "scene", scene_toml);
  h5::attr(par.id(), "scene_name", scene_name);
  h5::group(file_.id(), "/observables");
  auto box = h5::group(file_.id(), "/particles/grains/box");
  attr_ints(box.id(), "dimension", {3});
  h5::attr(box.id(), "boundary", std::vector<std::string>{"periodic", "none", "periodic"});
  h5::flush(file_.id());
}

void RunFile::observe(const std::string& name, int64_t step, double time, double value) {
  pending_.push_back({name, step, time, value});
}

void RunFile::flush() {
  for (const auto& p : pending_) {
    auto it = observables_.find(p.name);
    if (it == observables_.end()) {
      auto g = h5::group(file_.id(), "/observables");
      it = observables_.emplace(p.name, h5::Series(g.id(), p.name, {})).first;
    }
    it->second.append(p.step, p.time, &p.value);
  }
  pending_.clear();
  h5::flush(file_.id());
}

void RunFile::snapshot(const World& w) {
  const Particles& p = w.p;
  const hsize_t n = p.size();
  auto grains = h5::group(file_.id(), "/particles/grains");
  auto frame = [&](const std::string& name, std::vector<hsize_t> dims, const void* data, bool integer = false) {
    auto it = frames_.find(name);
    if (it == frames_.end()) it = frames_.emplace(name, h5::Series(grains.id(), name, dims, integer)).first;
    it->second.append(w.step, w.time, data);
  };
  frame("position", {n, 3}, flat(p.pos));
  frame("velocity", {n, 3}, flat(p.vel));
  frame("angular_velocity", {n, 3}, flat(p.omega));
  frame("force", {n, 3}, flat(p.force));
  frame("radius", {n}, p.radius.data());
  frame("id", {n}, p.id.data(), true);
  std::vector<int64_t> body(p.body.begin(), p.body.end());
  frame("body", {n}, body.data(), true);
  {
    auto box = h5::group(file_.id(), "/particles/grains/box");
    const double edges[3] = {w.box.Lx, w.plates[1].y - w.plates[0].y, w.box.Lz};
    auto it = frames_.find("box/edges");
    if (it == frames_.end()) it = frames_.emplace("box/edges", h5::Series(box.id(), "edges", {3})).first;
    it->second.append(w.step, w.time, edges);
  }

  // The complete state for an exact restart (replaced at every snapshot).
  h5::remove(file_.id(), "/restart");
  auto r = h5::group(file_.id(), "/restart");
  h5::attr(r.id(), "phase", int64_t(w.phase));
  h5::attr(r.id(), "step", w.step);
  h5::attr(r.id(), "prepare_steps", w.prepare_steps);
  h5::attr(r.id(), "time", w.time);
  h5::attr(r.id(), "strain", w.strain);
  h5::attr(r.id(), "dt", w.dt);
  h5::attr(r.id(), "plate_speed", w.plate_speed);
  h5::attr(r.id(), "neighbour_builds", w.neighbour_builds);
  h5::attr(r.id(), "Lx", w.box.Lx);
  h5::attr(r.id(), "Lz", w.box.Lz);
  std::vector<double> plates;
  for (const auto& pl : w.plates)
    for (double v : {pl.y, pl.vel.x, pl.vel.y, pl.vel.z, pl.mass, pl.force.x, pl.force.y, pl.force.z})
      plates.push_back(v);
  h5::write(r.id(), "plates", {2, 8}, plates.data());
  write_vec3(r.id(), "pos", p.pos);
  write_vec3(r.id(), "vel", p.vel);
  write_vec3(r.id(), "omega", p.omega);
  write_vec3(r.id(), "force", p.force);
  write_vec3(r.id(), "torque", p.torque);
  h5::write(r.id(), "radius", {n}, p.radius.data());
  h5::write(r.id(), "mass", {n}, p.mass.data());
  h5::write(r.id(), "inertia", {n}, p.inertia.data());
  write_ints(r.id(), "id", p.id);
  write_ints(r.id(), "body", p.body);
  write_vec3(r.id(), "ref_pos", w.ref_pos);
  const Pairs& q = w.pairs;
  write_ints(r.id(), "pair_i", q.i);
  write_ints(r.id(), "pair_j", q.j);
  write_vec3(r.id(), "pair_spring", q.spring);
  write_vec3(r.id(), "pair_normal", q.normal);
  write_vec3(r.id(), "pair_branch", q.branch);
  write_vec3(r.id(), "pair_f_contact", q.f_contact);
  write_vec3(r.id(), "pair_t_contact_i", q.t_contact_i);
  write_vec3(r.id(), "pair_t_contact_j", q.t_contact_j);
  h5::write(r.id(), "pair_gap", {hsize_t(q.size())}, q.gap.data());
  write_ints(r.id(), "pair_contact", q.contact);
  h5::attr(r.id(), "ref_step", w.ref_step);
  h5::attr(r.id(), "ref_strain", w.ref_strain);
  if (q.lubricated) {
    write_ints(r.id(), "pair_edge", q.edge);
    h5::write(r.id(), "pair_lub_fn", {hsize_t(q.size())}, q.lub_fn.data());
  }
  for (int k = 0; k < 2; ++k) {
    const std::string s = std::to_string(k);
    write_vec3(r.id(), "wall_spring" + s, w.walls.spring[k]);
    write_vec3(r.id(), "wall_force" + s, w.walls.force[k]);
    write_vec3(r.id(), "wall_torque" + s, w.walls.torque[k]);
    h5::write(r.id(), "wall_gap" + s, {n}, w.walls.gap[k].data());
  }
}

void RunFile::pairs_frame(const World& w) {
  const Pairs& q = w.pairs;
  const Particles& p = w.p;
  std::vector<int64_t> ids[2];
  std::vector<Vec3> normal, branch, vt, fc, fln, fls, ti, tj;
  std::vector<double> gap, vn;
  std::vector<int64_t> contact;
  for (std::size_t k = 0; k < q.size(); ++k) {
    const bool lub = q.lubricated && (q.lub_coef[4 * k] != 0 || q.lub_coef[4 * k + 1] != 0);
    if (!q.contact[k] && !lub) continue;
    const uint32_t a = q.i[k], b = q.j[k];
    const Vec3 l = q.branch[k];
    const double d = norm(l);
    const Vec3 n = l / d, dv = p.vel[b] - p.vel[a];
    // objective tangential velocity of model.md section 3
    const Vec3 wn = cross(n, dv) / d;
    ids[0].push_back(p.id[a]);
    ids[1].push_back(p.id[b]);
    normal.push_back(n);
    branch.push_back(l);
    gap.push_back(q.gap[k]);
    vn.push_back(dot(dv, n));
    vt.push_back(cross(n, (p.omega[a] - wn) * p.radius[a] + (p.omega[b] - wn) * p.radius[b]));
    fc.push_back(q.f_contact[k]);
    fln.push_back(q.lubricated ? q.f_lub_normal[k] : Vec3{});
    fls.push_back(q.lubricated ? q.f_lub_shear[k] : Vec3{});
    ti.push_back(q.t_contact_i[k] + (q.lubricated ? q.t_lub_i[k] : Vec3{}));
    tj.push_back(q.t_contact_j[k] + (q.lubricated ? q.t_lub_j[k] : Vec3{}));
    contact.push_back(q.contact[k]);
  }
  char name[32];
  std::snprintf(name, sizeof name, "/pairs/%06ld", pair_frames_++);
  auto g = h5::group(file_.id(), name);
  h5::attr(g.id(), "step", w.step);
  h5::attr(g.id(), "time", w.time);
  h5::attr(g.id(), "strain", w.strain);
  h5::attr(
      g.id(), "box_edges",
      std::to_string(w.box.Lx) + " " + std::to_string(w.plates[1].y - w.plates[0].y) + " " + std::to_string(w.box.Lz));
  const hsize_t m = gap.size();
  h5::write(g.id(), "id_i", {m}, ids[0].data());
  h5::write(g.id(), "id_j", {m}, ids[1].data());
  write_vec3(g.id(), "normal", normal);
  write_vec3(g.id(), "branch", branch);
  h5::write(g.id(), "gap", {m}, gap.data());
  h5::write(g.id(), "v_n", {m}, vn.data());
  write_vec3(g.id(), "v_t", vt);
  write_vec3(g.id(), "f_contact", fc);
  write_vec3(g.id(), "f_lub_normal", fln);
  write_vec3(g.id(), "f_lub_shear", fls);
  write_vec3(g.id(), "torque_i", ti);
  write_vec3(g.id(), "torque_j", tj);
  h5::write(g.id(), "contact", {m}, contact.data());
}

std::string read_scene_toml(const std::string& path) {
  auto f = h5::open_file(path);
  auto par = h5::group(f.id(), "/parameters");
  return h5::attr_string(par.id(), "scene");
}

RestartData load_restart(const std::string& path, World& w) {
  auto f = h5::open_file(path);
  if (!h5::exists(f.id(), "/restart")) throw h5::Error(path + ": no /restart state (no snapshot was written)");
  RestartData out;
  auto r = h5::group(f.id(), "/restart");
  w.phase = Phase(h5::attr_int(r.id(), "phase"));
  w.step = h5::attr_int(r.id(), "step");
  w.prepare_steps = h5::attr_int(r.id(), "prepare_steps");
  w.time = h5::attr_double(r.id(), "time");
  w.strain = h5::attr_double(r.id(), "strain");
  w.dt = out.dt = h5::attr_double(r.id(), "dt");
  w.plate_speed = h5::attr_double(r.id(), "plate_speed");
  w.neighbour_builds = h5::attr_int(r.id(), "neighbour_builds");
  w.box.Lx = h5::attr_double(r.id(), "Lx");
  w.box.Lz = h5::attr_double(r.id(), "Lz");
  const auto plates = h5::read_double(r.id(), "plates");
  for (int k = 0; k < 2; ++k) {
    const double* v = &plates[8 * k];
    w.plates[k] = Plate{v[0], {v[1], v[2], v[3]}, v[4], {v[5], v[6], v[7]}};
  }
  Particles& p = w.p;
  p.pos = read_vec3(r.id(), "pos");
  p.vel = read_vec3(r.id(), "vel");
  p.omega = read_vec3(r.id(), "omega");
  p.force = read_vec3(r.id(), "force");
  p.torque = read_vec3(r.id(), "torque");
  p.radius = h5::read_double(r.id(), "radius");
  p.mass = h5::read_double(r.id(), "mass");
  p.inertia = h5::read_double(r.id(), "inertia");
  p.id = read_ints<int64_t>(r.id(), "id");
  p.body = read_ints<uint8_t>(r.id(), "body");
  w.ref_pos = read_vec3(r.id(), "ref_pos");
  Pairs& q = w.pairs;
  q.i = read_ints<uint32_t>(r.id(), "pair_i");
  q.j = read_ints<uint32_t>(r.id(), "pair_j");
  q.spring = read_vec3(r.id(), "pair_spring");
  q.normal = read_vec3(r.id(), "pair_normal");
  q.branch = read_vec3(r.id(), "pair_branch");
  q.f_contact = read_vec3(r.id(), "pair_f_contact");
  q.t_contact_i = read_vec3(r.id(), "pair_t_contact_i");
  q.t_contact_j = read_vec3(r.id(), "pair_t_contact_j");
  q.gap = h5::read_double(r.id(), "pair_gap");
  q.contact = read_ints<uint8_t>(r.id(), "pair_contact");
  w.ref_step = h5::attr_int(r.id(), "ref_step");
  w.ref_strain = h5::attr_double(r.id(), "ref_strain");
  if (h5::exists(r.id(), "pair_edge")) {
    q.lubricated = true;
    const std::size_t m = q.i.size();
    q.edge = read_ints<uint8_t>(r.id(), "pair_edge");
    q.lub_fn = h5::read_double(r.id(), "pair_lub_fn");
    q.f_lub_normal.assign(m, {});
    q.f_lub_shear.assign(m, {});
    q.t_lub_i.assign(m, {});
    q.t_lub_j.assign(m, {});
    q.lub_coef.assign(4 * m, 0);
    q.lub_rate.assign(m, 0);
  }
  for (int k = 0; k < 2; ++k) {
    const std::string s = std::to_string(k);
    w.walls.spring[k] = read_vec3(r.id(), "wall_spring" + s);
    w.walls.force[k] = read_vec3(r.id(), "wall_force" + s);
    w.walls.torque[k] = read_vec3(r.id(), "wall_torque" + s);
    w.walls.gap[k] = h5::read_double(r.id(), "wall_gap" + s);
  }
  // Observables up to the restart step (a run killed later may have recorded more).
  if (h5::exists(f.id(), "/observables")) {
    auto g = h5::group(f.id(), "/observables");
    hsize_t count = 0;
    H5Gget_num_objs(g.id(), &count);
    for (hsize_t k = 0; k < count; ++k) {
      char name[256];
      H5Gget_objname_by_idx(g.id(), k, name, sizeof name);
      auto e = h5::group(g.id(), name);
      const auto steps = h5::read_int(e.id(), "step");
      const auto times = h5::read_double(e.id(), "time");
      const auto vals = h5::read_double(e.id(), "value");
      std::size_t keep = 0;
      while (keep < steps.size() && steps[keep] <= w.step) ++keep;
      out.observables[name] = std::vector<double>(vals.begin(), vals.begin() + keep);
      if (out.observed_steps.empty()) {
        out.observed_steps.assign(steps.begin(), steps.begin() + keep);
        out.observed_times.assign(times.begin(), times.begin() + keep);
      }
    }
  }
  return out;
}

}  // namespace densus
