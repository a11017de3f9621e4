// `densus run --restart`: the restart state (restart.h5:/restart) and the scene of a run read back into a
// World, the counterpart of RunFile::snapshot (ecs/io/snapshot.cpp).
#include <algorithm>
#include <filesystem>

#include "ecs/io/h5_tables.hpp"
#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/particle_order.hpp"

namespace densus {
using namespace h5_tables;

namespace {
namespace fs = std::filesystem;

// Whether `path` is an HDF5 file densus wrote a run into: an HDF5 file with /parameters and its `scene`.
void check_run_file(const std::string& path) {
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw SceneError(path +
                     " is not an HDF5 file: --restart takes a densus run (its output directory, its run.h5 or "
                     "its restart.h5)");
  auto f = h5::open_file(path);
  if (H5Lexists(f.id(), "/parameters", H5P_DEFAULT) <= 0 ||
      H5Aexists_by_name(f.id(), "/parameters", "scene", H5P_DEFAULT) <= 0)
    throw SceneError(path +
                     " is not a densus run: it has no /parameters scene (a densus run.h5 holds /h5md, "
                     "/parameters with the scene, /observables and /restart)");
}

// The particle frames of a run.h5 (0 without any) and the step of the last.
std::pair<std::size_t, int64_t> frames(hid_t run) {
  if (!h5::exists(run, "/particles/grains/position/step")) return {0, -1};
  const auto steps = h5::read_int(run, "/particles/grains/position/step");
  return {steps.size(), steps.empty() ? -1 : steps.back()};
}

// Says what is wrong when the state file of `f` holds no /restart group.
void check_state(const RestartFiles& f) {
  const bool beside = f.state != f.run;  // restart.h5 beside run.h5 (else an older run.h5 holding /restart itself)
  if (beside && fs::exists(f.state)) {
    if (H5Fis_hdf5(f.state.c_str()) <= 0)
      throw SceneError(f.state + " is not an HDF5 file: not a densus restart state");
    auto sf = h5::open_file(f.state);
    if (H5Lexists(sf.id(), "/restart", H5P_DEFAULT) <= 0 || H5Oexists_by_name(sf.id(), "/restart", H5P_DEFAULT) <= 0)
      throw SceneError(f.state + " holds no /restart group: not a densus restart state");
    return;
  }
  auto rf = h5::open_file(f.run);
  H5L_info_t link{};
  const bool linked =
      H5Lexists(rf.id(), "/restart", H5P_DEFAULT) > 0 && H5Lget_info(rf.id(), "/restart", &link, H5P_DEFAULT) >= 0;
  if (linked && link.type != H5L_TYPE_EXTERNAL && H5Oexists_by_name(rf.id(), "/restart", H5P_DEFAULT) > 0) return;
  const std::string state = (fs::path(f.run).parent_path() / "restart.h5").string();
  if (!linked && !beside)
    throw SceneError(f.run + " has no /restart state and there is no " + state + ": nothing to continue from");
  const auto [n, last] = frames(rf.id());
  if (n > 0)
    throw SceneError(state + " is missing: " + f.run +
                     " keeps its restart state there (its /restart links to it), and "
                     "the run saved it (run.h5 holds " +
                     std::to_string(n) + " particle frames, the last at step " + std::to_string(last) +
                     "). Copy restart.h5 together with run.h5");
  throw SceneError(state + " is missing: " + f.run +
                   " keeps its restart state there (its /restart links to it); the "
                   "run holds no particle frame, so it stopped before it saved a state, or restart.h5 was not copied "
                   "with run.h5");
}
}  // namespace

RestartFiles find_restart(const std::string& arg) {
  const fs::path p(arg);
  std::error_code ec;
  if (!fs::exists(p, ec))
    throw SceneError("--restart " + arg +
                     ": no such file or directory (give the output directory of a run, its "
                     "run.h5 or its restart.h5)");
  RestartFiles f;
  const fs::path dir = p.parent_path();
  if (fs::is_directory(p, ec)) {
    f = {(p / "run.h5").string(), (p / "restart.h5").string()};
    if (!fs::exists(f.run, ec))
      throw SceneError("--restart " + arg +
                       ": the directory holds no run.h5 (not the output directory of a densus run)");
  } else if (p.filename() == "restart.h5") {
    f = {(dir / "run.h5").string(), arg};
    if (!fs::exists(f.run, ec))
      throw SceneError(f.run + " is missing: a restart needs the run.h5 beside " + arg +
                       " (the run's scene and observables; copy the two together)");
  } else {
    const fs::path state = dir / "restart.h5";
    // an older run.h5 holds /restart itself (check_state says what is wrong when it does not)
    f = fs::exists(state, ec) ? RestartFiles{arg, state.string()} : RestartFiles{arg, arg};
  }
  check_run_file(f.run);
  return f;
}

std::string read_scene_toml(const std::string& arg) {
  const std::string path = find_restart(arg).run;
  auto f = h5::open_file(path);
  auto par = h5::group(f.id(), "/parameters");
  return h5::attr_string(par.id(), "scene");
}

RestartPoint read_restart_point(const std::string& arg) {
  RestartPoint pt;
  pt.files = find_restart(arg);
  check_state(pt.files);
  auto sf = h5::open_file(pt.files.state);
  auto r = h5::group(sf.id(), "/restart");
  pt.phase = Phase(h5::attr_int(r.id(), "phase"));
  pt.step = h5::attr_int(r.id(), "step");
  pt.strain = h5::attr_double(r.id(), "strain");
  pt.time = h5::attr_double(r.id(), "time");
  return pt;
}

RestartData load_restart(const std::string& arg, World& w) {
  const RestartFiles files = find_restart(arg);
  check_state(files);
  auto f = h5::open_file(files.run);
  auto sf = h5::open_file(files.state);
  RestartData out;
  auto r = h5::group(sf.id(), "/restart");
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
  w.box.Ly = w.box.le_offset = w.box.le_speed = 0;
  w.ref_box = w.box;
  if (h5::exists(r.id(), "lees_edwards")) {
    const auto le = h5::read_double(r.id(), "lees_edwards");
    if (le.size() != 8)
      throw h5::Error("/restart/lees_edwards holds " + std::to_string(le.size()) + " values, expected 8");
    w.box.Ly = le[0];
    w.box.le_offset = le[1];
    w.box.le_speed = le[2];
    w.ref_box = Box{le[3], le[4], le[5], le[6], le[7]};
  }
  const auto plates = h5::read_double(r.id(), "plates");
  for (int k = 0; k < 2; ++k) {
    const double* v = &plates[8 * k];
    w.plates[k] = Plate{v[0], {v[1], v[2], v[3]}, v[4], {v[5], v[6], v[7]}};
  }
  Particles& p = w.p;
  // the fields of ecs/components/particle_fields.hpp, each as many as the positions (read first)
  p.pos = read_vec3(r.id(), "pos");
  const std::size_t n = p.pos.size();
  p.for_each_field([&](const ParticleFieldInfo& f, auto& v) {
    if (static_cast<const void*>(&v) != static_cast<const void*>(&p.pos))
      v = read_field<typename std::remove_reference_t<decltype(v)>::value_type>(r.id(), f.name, n);
  });
  w.ref_pos = read_vec3(r.id(), "ref_pos");
  Pairs& q = w.pairs;
  q.i = read_ints<uint32_t>(r.id(), "pair_i");
  q.j = read_ints<uint32_t>(r.id(), "pair_j");
  w.ref_step = h5::attr_int(r.id(), "ref_step");
  w.ref_strain = h5::attr_double(r.id(), "ref_strain");
  if (H5Lexists(r.id(), "energy", H5P_DEFAULT) > 0) w.energy.load(h5::read_double(r.id(), "energy"));
  // A lubricated run saved its lub_only restart fields; the others start from zero (written before read).
  q.lubricated = false;
  for (const PairFieldInfo& f : pair_fields())
    if (f.lub_only && f.restart && h5::exists(r.id(), std::string("pair_") + f.name)) q.lubricated = true;
  q.for_each_field([&](const PairFieldInfo& f, auto& v) {
    using T = typename std::remove_reference_t<decltype(v)>::value_type;
    if (f.lub_only && !q.lubricated) return v.clear();
    const std::string name = std::string("pair_") + f.name;
    if (f.restart)
      v = read_field<T>(r.id(), name, q.i.size() * std::size_t(f.width));
    else
      v.assign(q.i.size() * std::size_t(f.width), T{});
  });
  for (int k = 0; k < 2; ++k) {
    const std::string s = std::to_string(k);
    w.walls.spring[k] = read_vec3(r.id(), "wall_spring" + s);
    w.walls.force[k] = read_vec3(r.id(), "wall_force" + s);
    w.walls.torque[k] = read_vec3(r.id(), "wall_torque" + s);
    w.walls.gap[k] = h5::read_double(r.id(), "wall_gap" + s);
  }
  w.fluid = Fluid{};
  if (h5::exists(r.id(), "flow_build_pos")) {
    w.fluid.build_pos = read_vec3(r.id(), "flow_build_pos");
    w.fluid.build_y[0] = h5::attr_double(r.id(), "flow_build_y_bottom");
    w.fluid.build_y[1] = h5::attr_double(r.id(), "flow_build_y_top");
    if (h5::exists(r.id(), "flow_build_order")) {  // absent before the carried orders: METIS, as then
      w.fluid.build_order = read_ints<int32_t>(r.id(), "flow_build_order");
    }
  }
  if (h5::exists(r.id(), "flow_next_pos")) {
    w.fluid.next_pos = read_vec3(r.id(), "flow_next_pos");
    w.fluid.next_y[0] = h5::attr_double(r.id(), "flow_next_y_bottom");
    w.fluid.next_y[1] = h5::attr_double(r.id(), "flow_next_y_top");
    w.fluid.next_step = h5::attr_int(r.id(), "flow_next_step");
  }
  // Observables up to the restart step (a run killed later may have recorded more).
  if (h5::exists(f.id(), "/observables")) {
    auto g = h5::group(f.id(), "/observables");
    for (const std::string& name : h5::children(g.id())) {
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
