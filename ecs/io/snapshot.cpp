#include "ecs/io/snapshot.hpp"

#include "ecs/particle_order.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <type_traits>

#include "ecs/io/h5_tables.hpp"

namespace densus {
using namespace h5_tables;

RunFile::RunFile(const std::string& path, const std::string& scene_toml, const std::string& scene_name)
    : path_(path), restart_path_((std::filesystem::path(path).parent_path() / "restart.h5").string()) {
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
  // /restart -> restart.h5:/restart, resolved by HDF5 relative to run.h5's directory (h5py follows it).
  std::remove(restart_path_.c_str());  // a previous run's state in this directory is not this run's
  if (H5Lcreate_external("restart.h5", "/restart", file_.id(), "/restart", H5P_DEFAULT, H5P_DEFAULT) < 0)
    throw h5::Error("HDF5: cannot link /restart in " + path);
  h5::flush(file_.id());
}

void RunFile::link_history(const std::string& previous_run, int64_t step, double strain, double time,
                           const std::string& physics_changed, const std::string& run_changed) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path before = fs::weakly_canonical(fs::absolute(previous_run), ec);
  const fs::path here = fs::weakly_canonical(fs::absolute(path_), ec).parent_path();
  // Relative to this file's directory (HDF5 resolves an external link's relative name there first): the two runs
  // can move together; previous_run_absolute finds it when only this one moved.
  const std::string rel = before.lexically_relative(here).string();
  auto h = h5::group(file_.id(), "/history");
  h5::attr(h.id(), "restart_step", step);
  h5::attr(h.id(), "restart_strain", strain);
  h5::attr(h.id(), "restart_time", time);
  h5::attr(h.id(), "physics_changed", physics_changed);
  h5::attr(h.id(), "run_changed", run_changed);
  if (before == fs::weakly_canonical(fs::absolute(path_), ec)) {
    // a restart in place (--overwrite): the earlier leg's frames are what this file replaced
    h5::attr(h.id(), "previous_run", std::string("(replaced by this run, --overwrite)"));
    h5::flush(file_.id());
    return;
  }
  h5::attr(h.id(), "previous_run", rel.empty() ? before.string() : rel);
  h5::attr(h.id(), "previous_run_absolute", before.string());
  if (H5Lcreate_external((rel.empty() ? before.string() : rel).c_str(), "/", h.id(), "previous", H5P_DEFAULT,
                         H5P_DEFAULT) < 0)
    throw h5::Error("HDF5: cannot link /history/previous in " + path_);
  h5::flush(file_.id());
}

void RunFile::close() {
  flush();
  h5::close(file_, path_);
}

void RunFile::observe(const std::string& name, int64_t step, double time, double value) {
  pending_.push_back({name, step, time, value});
}

// What the next flush adds to run.h5 at most: per observable series a 256-row chunk of step, time and value
// for every 256 rows begun, and 12 KiB of HDF5 objects for a series not yet in the file (the first flush
// creates some 50 series: about 0.5 MB).
std::size_t RunFile::pending_bytes() const {
  std::map<std::string, std::size_t> rows;
  for (const auto& p : pending_) ++rows[p.name];
  std::size_t bytes = 0;
  for (const auto& [name, count] : rows)
    bytes += (count / 256 + 1) * 3 * 256 * 8 + (observables_.count(name) ? 0 : std::size_t(12) << 10);
  return bytes;
}

void RunFile::flush() {
  if (!file_) return;  // closed (or its close failed: nothing more can be written)
  // Observations are appended per series in one extension (a chunk of rows, not one value at a time),
  // in the order they were recorded.
  std::map<std::string, std::vector<const Pending*>> by_name;
  for (const auto& p : pending_) by_name[p.name].push_back(&p);
  for (const auto& [name, rows] : by_name) {
    auto it = observables_.find(name);
    if (it == observables_.end()) {
      auto g = h5::group(file_.id(), "/observables");
      it = observables_.emplace(name, h5::Series(g.id(), name, {})).first;
    }
    std::vector<int64_t> steps;
    std::vector<double> times, values;
    for (const Pending* p : rows) {
      steps.push_back(p->step);
      times.push_back(p->time);
      values.push_back(p->value);
    }
    it->second.append_many(rows.size(), steps.data(), times.data(), values.data());
  }
  pending_.clear();
  h5::flush(file_.id());
}

namespace {
// Bytes a snapshot adds at most (uncompressed frames, the restart state and its previous copy, which stays
// until the rename) plus 64 KiB for HDF5 metadata and summary.json: checked before anything is written.
// A new restart state (the previous one stays until the rename): twice the raw data, or 1.5 times the size
// the last state took on disk (HDF5 adds a header per dataset: 284 kB for 300 spheres whose raw state is
// about 140 kB), plus 64 KiB for HDF5 metadata and summary.json.
std::size_t restart_bytes(StateView v, std::size_t last_state) {
  const Pairs& q = v.get<key::pair_table>();
  const std::size_t n = v.get<key::particle_table>().size();
  std::size_t restart = n * (6 * 24 + 5 * 8 + 6 * 24 + 2 * 8) + q.size() * 16;  // particles, walls, i, j
  q.for_each_field([&](const PairFieldInfo& f, const auto& v) {
    if (f.restart) restart += v.size() * std::max<std::size_t>(sizeof(v[0]), 8);  // integers are saved as int64
  });
  return std::max(2 * restart, last_state + last_state / 2) + (64 << 10);
}
// A snapshot: the uncompressed frames and a restart state.
std::size_t snapshot_bytes(StateView v, std::size_t last_state) {
  return v.get<key::particle_table>().size() * (4 * 24 + 3 * 8) + 24 + restart_bytes(v, last_state);
}
}  // namespace

void RunFile::snapshot(SnapshotView v) {
  h5::ensure_space(path_, snapshot_bytes(v, last_state_bytes_) + pending_bytes());
  const Particles& p = v.get<key::particle_table>();
  const auto w = v.get<key::clock>();
  const Box& box_now = v.get<key::box>();
  const auto& plates = v.get<key::plates>();
  const auto network = v.get<key::fluid::network>();
  const auto& pressure = v.get<key::fluid::pressure>();
  const auto& volume = v.get<key::fluid::volume>();
  const hsize_t n = p.size();
  auto grains = h5::group(file_.id(), "/particles/grains");
  auto frame = [&](const std::string& name, std::vector<hsize_t> dims, const void* data, bool integer = false) {
    auto it = frames_.find(name);
    if (it == frames_.end()) it = frames_.emplace(name, h5::Series(grains.id(), name, dims, integer)).first;
    it->second.append(w.step, w.time, data);
  };
  // Frames in id order (particles reordered along a space-filling curve are stored otherwise; the
  // restart state below keeps the working order): a frame's row k is the same particle in every frame.
  const std::vector<uint32_t> by_id = id_order(p.id);
  auto rows = [&](const auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if (by_id.empty()) return std::vector<T>(v.begin(), v.end());
    std::vector<T> out(v.size());
    for (std::size_t k = 0; k < by_id.size(); ++k) out[k] = v[by_id[k]];
    return out;
  };
  frame("position", {n, 3}, flat(rows(p.pos)));
  frame("velocity", {n, 3}, flat(rows(p.vel)));
  frame("angular_velocity", {n, 3}, flat(rows(p.omega)));
  frame("force", {n, 3}, flat(rows(p.force)));
  frame("radius", {n}, rows(p.radius).data());
  frame("id", {n}, rows(p.id).data(), true);
  const std::vector<uint8_t> body8 = rows(p.body);
  std::vector<int64_t> body(body8.begin(), body8.end());
  frame("body", {n}, body.data(), true);
  {
    auto box = h5::group(file_.id(), "/particles/grains/box");
    const double edges[3] = {box_now.Lx, plates[1].y - plates[0].y, box_now.Lz};
    auto it = frames_.find("box/edges");
    if (it == frames_.end()) it = frames_.emplace("box/edges", h5::Series(box.id(), "edges", {3})).first;
    it->second.append(w.step, w.time, edges);
  }

  // DEM-PFV: one group per frame (the pore count changes at every network build), /fluid/NNNNNN.
  if (!pressure.empty()) {
    char name[32];
    std::snprintf(name, sizeof name, "/fluid/%06ld", fluid_frames_++);
    auto g = h5::group(file_.id(), name);
    h5::attr(g.id(), "step", w.step);
    h5::attr(g.id(), "time", w.time);
    const hsize_t np = pressure.size();
    h5::write(g.id(), "pressure", {np}, pressure.data());
    h5::write(g.id(), "volume", {np}, volume.data());
    if (by_id.empty()) {
      write_ints(g.id(), "vertices", network.pore_vertices);
    } else {  // particle indices as rows of the id-ordered frames
      std::vector<uint32_t> row(by_id.size());
      for (std::size_t k = 0; k < by_id.size(); ++k) row[by_id[k]] = uint32_t(k);
      std::vector<int32_t> vertices = network.pore_vertices;
      for (int32_t& q : vertices)
        if (q >= 0) q = int32_t(row[std::size_t(q)]);
      write_ints(g.id(), "vertices", vertices);
    }
  }

  write_state(v);  // its space was part of the check above
}

void RunFile::save_state(StateView v) {
  h5::ensure_space(restart_path_, restart_bytes(v, last_state_bytes_) + pending_bytes());
  write_state(v);
}

void RunFile::write_state(StateView v) {
  const Particles& p = v.get<key::particle_table>();
  const auto w = v.get<key::clock>();
  const Box& box = v.get<key::lees_edwards>();
  const auto ref = v.get<key::neighbour_reference>();
  const auto network = v.get<key::fluid::network>();
  const auto next = v.get<key::fluid::next_network>();
  const WallContacts& walls = v.get<key::wall_table>();
  const hsize_t n = p.size();
  // The complete state for an exact restart, in restart.h5 (replaced atomically): run.h5 is flushed first,
  // so the state never names a frame or an observation that run.h5 may not hold.
  flush();
  h5::AtomicFile state(restart_path_);
  auto r = h5::group(state.id(), "/restart");
  h5::attr(r.id(), "phase", int64_t(w.phase));
  h5::attr(r.id(), "step", w.step);
  h5::attr(r.id(), "prepare_steps", w.prepare_steps);
  h5::attr(r.id(), "time", w.time);
  h5::attr(r.id(), "strain", w.strain);
  h5::attr(r.id(), "dt", w.dt);
  h5::attr(r.id(), "plate_speed", w.plate_speed);
  h5::attr(r.id(), "neighbour_builds", ref.builds);
  h5::attr(r.id(), "Lx", box.Lx);
  h5::attr(r.id(), "Lz", box.Lz);
  std::vector<double> plates;
  for (const auto& pl : v.get<key::plates>())
    for (double v : {pl.y, pl.vel.x, pl.vel.y, pl.vel.z, pl.mass, pl.force.x, pl.force.y, pl.force.z})
      plates.push_back(v);
  h5::write(r.id(), "plates", {2, 8}, plates.data());
  if (box.sheared()) {  // Lees-Edwards: L_y, the image offset and speed, and the box of the last neighbour build
    const Box& a = box;
    const Box& b = ref.box;
    const double le[8] = {a.Ly, a.le_offset, a.le_speed, b.Lx, b.Lz, b.Ly, b.le_offset, b.le_speed};
    h5::write(r.id(), "lees_edwards", {8}, le);
  }
  // the fields of ecs/components/particle_fields.hpp, under their names
  p.for_each_field([&](const ParticleFieldInfo& f, const auto& v) { write_field(r.id(), f.name, v, 1); });
  write_vec3(r.id(), "ref_pos", ref.pos);
  const Pairs& q = v.get<key::pair_table>();
  write_ints(r.id(), "pair_i", q.i);
  write_ints(r.id(), "pair_j", q.j);
  h5::attr(r.id(), "ref_step", ref.step);
  h5::attr(r.id(), "ref_strain", ref.strain);
  const std::vector<double> energy = v.get<key::energy>().save();  // the energy budget's sums (ecs/systems/energy.cpp)
  h5::write(r.id(), "energy", {energy.size()}, energy.data());
  q.for_each_field(
      [&](const PairFieldInfo& f, const auto& v) {  // the `restart` fields of ecs/components/pair_fields.hpp
        if (f.restart && (!f.lub_only || q.lubricated)) write_field(r.id(), std::string("pair_") + f.name, v, f.width);
      });
  if (!network.build_pos.empty()) {  // the inputs of the pore network: a restart rebuilds the same one
    write_vec3(r.id(), "flow_build_pos", network.build_pos);
    h5::attr(r.id(), "flow_build_y_bottom", network.build_y[0]);
    h5::attr(r.id(), "flow_build_y_top", network.build_y[1]);
    write_ints(r.id(), "flow_build_order", network.build_order);  // its factor's given order (empty: METIS's)
  }
  if (next.step >= 0) {  // a lagged build under way: its inputs and the step it is adopted at
    write_vec3(r.id(), "flow_next_pos", next.pos);
    h5::attr(r.id(), "flow_next_y_bottom", next.y[0]);
    h5::attr(r.id(), "flow_next_y_top", next.y[1]);
    h5::attr(r.id(), "flow_next_step", next.step);
  }
  for (int k = 0; k < 2; ++k) {
    const std::string s = std::to_string(k);
    write_vec3(r.id(), "wall_spring" + s, walls.spring[k]);
    write_vec3(r.id(), "wall_force" + s, walls.force[k]);
    write_vec3(r.id(), "wall_torque" + s, walls.torque[k]);
    h5::write(r.id(), "wall_gap" + s, {n}, walls.gap[k].data());
  }
  r.reset();
  state.commit();
  std::error_code ec;
  last_state_bytes_ = std::size_t(std::filesystem::file_size(restart_path_, ec));
  if (ec) last_state_bytes_ = 0;
}

namespace {

// The value an exported table field takes on plate row r (docs/pairs-format.md): the branch to the
// plate plane, the gap to it, the force from the plate, contact 1; every other field 0.
void plate_value(const char* name, const PairRows& rows, std::size_t r, Vec3* out) {
  const std::string n = name;
  if (n == "branch") *out = rows.plate_branch[r];
  if (n == "f_contact") *out = rows.plate_f_contact[r];
  if (n == "f_lub_normal") *out = rows.plate_f_lub_normal[r];
  if (n == "f_lub_shear") *out = rows.plate_f_lub_shear[r];
}
void plate_value(const char* name, const PairRows& rows, std::size_t r, double* out) {
  if (std::string(name) == "gap") *out = rows.plate_gap[r];
}
void plate_value(const char* name, const PairRows&, std::size_t, uint8_t* out) {
  if (std::string(name) == "contact") *out = 1;
}
template <class T>
void plate_value(const char*, const PairRows&, std::size_t, T*) {}

template <class T>
void write_rows(hid_t g, const std::string& name, const std::vector<T>& v) {
  if constexpr (std::is_same_v<T, Vec3>) {
    h5::write(g, name, {hsize_t(v.size()), 3}, flat(v), true);
  } else if constexpr (std::is_same_v<T, double>) {
    h5::write(g, name, {hsize_t(v.size())}, v.data(), true);
  } else {
    const std::vector<int64_t> buf(v.begin(), v.end());
    h5::write(g, name, {hsize_t(v.size())}, buf.data(), true);
  }
}

}  // namespace

void RunFile::pairs_frame(PairsFrameView v) {
  const Pairs& q = v.get<key::pair_table>();
  const PairRows& rows = v.get<key::pairs::rows>();
  const auto w = v.get<key::clock>();
  const Box& box = v.get<key::box>();
  const auto& plates = v.get<key::plates>();
  const std::size_t np = rows.pair.size(), m = rows.size();
  h5::ensure_space(path_, m * std::size_t(pair_fields().size() + 11) * 24 + (64 << 10));
  char name[32];
  std::snprintf(name, sizeof name, "/pairs/%06ld", pair_frames_++);
  auto g = h5::group(file_.id(), name);
  // The step, time and strain after the step and the box the observables of that step divide by; the
  // force instant (positions of the rows) and the plate planes at that instant.
  h5::attr(g.id(), "step", w.step);
  h5::attr(g.id(), "time", w.time);
  h5::attr(g.id(), "strain", w.strain);
  h5::attr(g.id(), "box_edges", std::vector<double>{box.Lx, plates[1].y - plates[0].y, box.Lz});
  h5::attr(g.id(), "force_time", rows.force_time);
  h5::attr(g.id(), "plate_y", std::vector<double>{rows.plate_y[0], rows.plate_y[1]});
  // The fields declared `exported` in ecs/components/pair_fields.hpp: the table's values on the sphere-sphere
  // rows (zeros where the scene does not compute them), then the plate rows. The table still holds
  // this step's values: only the particles, the plates and the clock changed since pair_rows.
  q.for_each_field([&](const PairFieldInfo& f, const auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (!f.exported) return;
    std::vector<T> out(m * std::size_t(f.width), T{});
    if (!v.empty())
      for (std::size_t r = 0; r < np; ++r)
        for (int c = 0; c < f.width; ++c) out[f.width * r + c] = v[f.width * rows.pair[r] + c];
    if (f.width == 1)
      for (std::size_t r = np; r < m; ++r) plate_value(f.name, rows, r - np, &out[r]);
    if constexpr (std::is_same_v<T, double>)
      if (f.width > 1) {
        h5::write(g.id(), f.name, {hsize_t(m), hsize_t(f.width)}, out.data(), true);
        return;
      }
    write_rows(g.id(), f.name, out);
  });
  write_rows(g.id(), "id_i", rows.id_i);
  write_rows(g.id(), "id_j", rows.id_j);
  write_rows(g.id(), "body", rows.body);
  write_rows(g.id(), "position_i", rows.position_i);
  write_rows(g.id(), "normal", rows.normal);
  write_rows(g.id(), "v_n", rows.v_n);
  write_rows(g.id(), "v_t", rows.v_t);
  write_rows(g.id(), "v_n_lub", rows.v_n_lub);
  write_rows(g.id(), "v_t_lub", rows.v_t_lub);
  write_rows(g.id(), "torque_i", rows.torque_i);
  write_rows(g.id(), "torque_j", rows.torque_j);
}

}  // namespace densus
