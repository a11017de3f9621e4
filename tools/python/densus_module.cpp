// The Python module `densus` (pybind11): a densus simulation driven from Python (docs/python.md).
//
//   import densus
//   sim = densus.Simulation("scenes/shear_dry.toml", set={"particles.count": 200})
//   sim.prepare()                  # particles, confinement, start of the shear
//   x = sim.particles["position"]  # a read-only view of the positions, no copy
//   sim.run_until(strain=0.1)      # steps in memory; x shows the new positions
//   summary = sim.run()            # on to the scene's own end as `densus run`, writing run.h5 and summary.json
//
// Particle arrays are views of the simulation's own buffers: they follow every step (a buffer never moves once
// the particles exist: ecs/particle_order.cpp) and keep the simulation alive. Rows are in the simulation's
// current order, which the neighbour rebuilds change (match rows by `id`). Pair arrays are views too, but the
// pair list is rebuilt with the neighbours: before each step a pair array still in use is handed the buffer it
// shows (the simulation continues on a copy), so it keeps the values of the moment it was read and never
// dangles. Every array is read-only.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <tbb/global_control.h>

#include <chrono>
#include <cstdlib>  // mkdtemp
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "ecs/io/scene.hpp"
#include "ecs/io/snapshot.hpp"
#include "ecs/run_error.hpp"
#include "ecs/simulation.hpp"

namespace py = pybind11;
using namespace densus;

namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "a Vec3 array is viewed as (n, 3) doubles");

// A Python value as the TOML text of a scene value (the syntax of `densus run --set`).
std::string toml_value(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();  // shortest exact decimal
  if (py::isinstance<py::str>(v)) return py::module_::import("json").attr("dumps")(v).cast<std::string>();
  if (py::isinstance<py::list>(v) || py::isinstance<py::tuple>(v)) {
    std::string s = "[";
    for (const auto& x : v) s += (s.size() > 1 ? ", " : "") + toml_value(x);
    return s + "]";
  }
  throw py::type_error("a scene value is a bool, int, float, str or list, not " +
                       py::str(py::type::of(v)).cast<std::string>());
}

// {"section.key": value} or {"section": {"key": value}} (or both) as flat "section.key" -> TOML text.
std::map<std::string, std::string> flat_keys(const py::dict& d) {
  std::map<std::string, std::string> out;
  for (const auto& [k, v] : d) {
    const std::string key = py::str(k);
    if (py::isinstance<py::dict>(v)) {
      for (const auto& [k2, v2] : v.cast<py::dict>()) out[key + "." + py::str(k2).cast<std::string>()] = toml_value(v2);
    } else {
      out[key] = toml_value(v);
    }
  }
  return out;
}

// The overrides `set`: a dict as above, or "section.key=value" strings.
std::vector<std::string> assignments(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [k, v] : flat_keys(set.cast<py::dict>())) out.push_back(k + "=" + v);
  } else if (py::isinstance<py::str>(set)) {
    out.push_back(set.cast<std::string>());
  } else {
    for (const auto& s : set) out.push_back(py::str(s));
  }
  return out;
}

// A dict scene as a TOML file's text: [section] key = value.
std::string scene_text(const py::dict& d) {
  std::map<std::string, std::vector<std::string>> sections;
  for (const auto& [key, value] : flat_keys(d)) {
    const auto dot = key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == key.size())
      throw SceneError("scene dict: key '" + key + "': expected section.key (or {section: {key: value}})");
    sections[key.substr(0, dot)].push_back(key.substr(dot + 1) + " = " + value);
  }
  std::string text;
  for (const auto& [section, lines] : sections) {
    text += "[" + section + "]\n";
    for (const auto& l : lines) text += l + "\n";
  }
  return text;
}

// The buffer of a pair field handed to the arrays that view it (see the file's comment): `live` is the
// simulation's vector until the next step, when `detach` moves its buffer here and gives the simulation a copy.
struct PairBuffer {
  virtual ~PairBuffer() = default;
  virtual void detach() = 0;
  py::object owner;  // the Python Simulation, alive while the buffer is still the simulation's
};

template <class T>
struct PairBufferOf : PairBuffer {
  std::vector<T>* live = nullptr;
  std::vector<T> kept;
  void detach() override {
    if (!live) return;
    kept = std::move(*live);  // the buffer the arrays point into, now theirs
    *live = kept;             // the simulation continues on a copy of the same values
    live = nullptr;
    owner = py::object();
  }
};

class PySimulation {
 public:
  PySimulation(const py::object& scene, const py::object& set, const py::object& out, int threads, bool quiet,
               const py::object& restart, bool overwrite)
      : threads_(threads), overwrite_(overwrite) {
    py::object fspath = py::module_::import("os").attr("fspath");
    RunOptions opt;
    opt.threads = threads;
    opt.quiet = quiet;
    opt.catch_signals = true;  // Ctrl-C in run(): the run stops cleanly (status "interrupted"), then KeyboardInterrupt
    Scene sc;
    if (!restart.is_none()) {
      if (!scene.is_none()) throw SceneError("restart= takes its scene from the run file; give no scene");
      opt.restart = py::str(fspath(restart));
      sc = load_scene_text(read_scene_toml(opt.restart), opt.restart + ":/parameters/scene");
    } else if (py::isinstance<py::dict>(scene)) {
      sc = load_scene_text(scene_text(scene.cast<py::dict>()), "python");
    } else if (!scene.is_none()) {
      sc = load_scene_file(py::str(fspath(scene)));
    } else {
      throw SceneError("no scene: give a scene file, a dict of keys, or restart=RUN");
    }
    for (const auto& a : assignments(set)) sc.set(a);
    temp_out_ = out.is_none();
    out_ = temp_out_ ? make_temp_dir("densus-run-") : std::string(py::str(fspath(out)));
    opt.out_dir = out_;
    scene_toml_ = sc.to_toml();
    restart_ = !opt.restart.empty();
    sim_ = std::make_unique<Simulation>(std::move(sc), opt);
  }

  ~PySimulation() {
    if (!temp_out_) return;
    std::error_code ec;  // the temporary directory of a simulation that never ran: nothing to keep
    if (std::filesystem::is_empty(out_, ec)) std::filesystem::remove(out_, ec);
  }

  World& world() { return sim_->world(); }
  const World& world() const { return sim_->world(); }

  void prepare() {
    usable("prepare");
    if (restart_) throw std::runtime_error("prepare: a restarted simulation is continued by run() (its state is read there)");
    detach_pairs();
    Threads t(threads_);
    py::gil_scoped_release free;
    sim_->prepare_shear();
  }

  void step(int64_t n) {
    set_up("step");
    advance([left = n]() mutable { return left-- <= 0; });
  }

  std::string run_until(std::optional<double> strain, std::optional<int64_t> steps) {
    set_up("run_until");
    if (world().phase != Phase::shear) prepare();
    const World& w = world();
    std::string why;
    advance([&] {
      if (strain && w.strain >= *strain)
        why = "strain";
      else if (steps && w.step >= *steps)
        why = "steps";
      else if (!strain && !steps && sim_->finished())
        why = "end";
      return !why.empty();
    });
    return why;
  }

  py::dict run() {
    usable("run");
    namespace fs = std::filesystem;
    for (const char* name : {"run.h5", "summary.json"})
      if (!overwrite_ && fs::exists(fs::path(out_) / name))
        throw SceneError(out_ + " already holds a run (" + name +
                         "): not overwriting it; give another out= or overwrite=True");
    detach_pairs();
    ended_ = true;  // run() closes its run file: no step after it (a restart continues the run)
    {
      py::gil_scoped_release free;
      sim_->run();
    }
    if (sim_->interrupted()) {
      PyErr_SetString(PyExc_KeyboardInterrupt, sim_->interruption().c_str());
      throw py::error_already_set();
    }
    return read_json(fs::path(out_) / "summary.json");
  }

  py::dict summary() {
    namespace fs = std::filesystem;
    if (ended_) return read_json(fs::path(out_) / "summary.json");
    set_up("summary");
    const std::string dir = make_temp_dir("densus-summary-");
    py::dict d;
    try {
      const bool shear = world().phase == Phase::shear;
      sim_->write_summary_to(dir, shear && sim_->finished() ? "ok" : "running", wall_, shear ? world().step : 0);
      d = read_json(fs::path(dir) / "summary.json");
    } catch (...) {
      fs::remove_all(dir);
      throw;
    }
    fs::remove_all(dir);
    return d;
  }

  // Particle components: views that follow the simulation (their base is the Python Simulation).
  py::dict particles(const py::object& self) {
    Particles& p = world().p;
    py::dict d;
    // every field of ecs/components/particle_fields.hpp, under its public name
    p.for_each_field([&](const ParticleFieldInfo& f, auto& v) { d[f.public_name] = view(v, self); });
    return d;
  }

  // Pair components (i, j and every field of ecs/components/pair_fields.hpp): views of the moment they are read.
  py::dict pairs(const py::object& self) {
    Pairs& q = world().pairs;
    py::dict d;
    d["i"] = pair_view(q.i, 1, self);
    d["j"] = pair_view(q.j, 1, self);
    q.for_each_field([&](const PairFieldInfo& f, auto& v) { d[f.name] = pair_view(v, f.width, self); });
    return d;
  }

  // The observables recorded so far (copies: the series grow).
  py::dict observables() const {
    const Observables& o = sim_->observables();
    py::dict d;
    d["step"] = py::array_t<int64_t>(py::ssize_t(o.step.size()), o.step.data());
    d["time"] = py::array_t<double>(py::ssize_t(o.time.size()), o.time.data());
    for (const auto& [name, v] : o.values) d[name.c_str()] = py::array_t<double>(py::ssize_t(v.size()), v.data());
    return d;
  }

  const std::string& out() const { return out_; }
  const std::string& scene_toml() const { return scene_toml_; }
  bool ended() const { return ended_; }
  bool finished() {
    if (ended_) return true;
    return world().phase == Phase::shear && world().p.size() > 0 && sim_->finished();
  }

 private:
  // max_allowed_parallelism for the steps taken here (run() sets its own from the same number)
  struct Threads {
    std::optional<tbb::global_control> c;
    explicit Threads(int n) {
      if (n > 0) c.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(n));
    }
  };

  void usable(const char* what) const {
    if (ended_)
      throw std::runtime_error(std::string(what) + ": this simulation's run has ended (its outputs are in " + out_ +
                               "); continue it with densus.Simulation(restart=...)");
  }

  void set_up(const char* what) {
    usable(what);
    if (restart_) throw std::runtime_error(std::string(what) + ": a restarted simulation is continued by run()");
    if (world().p.size() == 0) {
      Threads t(threads_);
      sim_->setup_particles();
    }
  }

  // Steps until `done` says stop, the GIL released; Ctrl-C is looked at every 200 steps (KeyboardInterrupt
  // then, at a step boundary: the state is whole and can be stepped on).
  template <class Done>
  void advance(Done done) {
    detach_pairs();
    Threads t(threads_);
    for (bool more = true; more;) {
      const auto t0 = std::chrono::steady_clock::now();
      {
        py::gil_scoped_release free;
        for (int k = 0; k < 200; ++k) {
          if (done()) {
            more = false;
            break;
          }
          sim_->step();
        }
      }
      wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      check_buffers();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
  }

  static py::dict read_json(const std::filesystem::path& path) {
    py::object f = py::module_::import("builtins").attr("open")(path.string());
    py::object d = py::module_::import("json").attr("load")(f);
    f.attr("close")();
    return d;
  }

  static std::string make_temp_dir(const char* prefix) {
    std::string t = (std::filesystem::temp_directory_path() / (std::string(prefix) + "XXXXXX")).string();
    if (!mkdtemp(t.data())) throw std::runtime_error("cannot create a temporary directory " + t);
    return t;
  }

  template <class T>
  static py::array array_of(std::vector<T>& v, int width, const py::handle& base) {
    static_assert(std::is_same_v<T, Vec3> || std::is_arithmetic_v<T>);
    py::array a;
    if constexpr (std::is_same_v<T, Vec3>) {
      a = py::array_t<double>({py::ssize_t(v.size()), py::ssize_t(3)},
                              {py::ssize_t(sizeof(Vec3)), py::ssize_t(sizeof(double))},
                              reinterpret_cast<double*>(v.data()), base);
    } else if (width == 1) {
      a = py::array_t<T>({py::ssize_t(v.size())}, {py::ssize_t(sizeof(T))}, v.data(), base);
    } else {
      a = py::array_t<T>({py::ssize_t(v.size() / std::size_t(width)), py::ssize_t(width)},
                         {py::ssize_t(width * sizeof(T)), py::ssize_t(sizeof(T))}, v.data(), base);
    }
    a.attr("setflags")(py::arg("write") = false);
    return a;
  }

  template <class T>
  py::array view(std::vector<T>& v, const py::object& self) {
    if (!v.empty()) watched_[static_cast<const void*>(&v)] = static_cast<const void*>(v.data());
    return array_of(v, 1, self);
  }

  template <class T>
  py::array pair_view(std::vector<T>& v, int width, const py::object& self) {
    // one buffer object per field until the next step, shared by every array read in between
    std::shared_ptr<PairBuffer> b;
    if (auto it = leases_.find(&v); it != leases_.end()) b = it->second.lock();
    if (!b) {
      auto nb = std::make_shared<PairBufferOf<T>>();
      nb->live = &v;
      nb->owner = self;
      b = nb;
      leases_[&v] = b;
    }
    return array_of(v, width, py::cast(b));
  }

  void detach_pairs() {
    for (auto& [vec, weak] : leases_)
      if (auto b = weak.lock()) b->detach();
    leases_.clear();
  }

  // A particle buffer that moved would leave the arrays given out pointing at freed memory: said at once.
  void check_buffers() {
    const Particles& p = world().p;
    for (const auto* v : {&p.pos, &p.vel, &p.omega, &p.force, &p.torque}) check(v);
    for (const auto* v : {&p.radius, &p.mass, &p.inertia}) check(v);
    check(&p.id);
    check(&p.body);
  }

  template <class V>
  void check(const V* v) {
    const auto it = watched_.find(static_cast<const void*>(v));
    if (it != watched_.end() && it->second != static_cast<const void*>(v->data()))
      throw std::logic_error("densus: a particle buffer moved during a step; the arrays read before are invalid");
  }

  std::unique_ptr<Simulation> sim_;
  int threads_;
  bool overwrite_ = false, temp_out_ = false, restart_ = false, ended_ = false;
  std::string out_, scene_toml_;
  double wall_ = 0;
  std::map<const void*, const void*> watched_;               // particle vector -> its buffer when viewed
  std::map<const void*, std::weak_ptr<PairBuffer>> leases_;  // pair vector -> the arrays' buffer
};

}  // namespace

PYBIND11_MODULE(densus, m) {
  m.doc() = "densus, a simulator of dense suspensions, driven from Python (docs/python.md). The command line "
            "(`densus run`) stays the main entry; this module builds the same Simulation from a scene file or a dict.";
  py::register_exception<SceneError>(m, "SceneError", PyExc_ValueError);
  py::register_exception<RunError>(m, "RunError", PyExc_RuntimeError);
  py::class_<PairBuffer, std::shared_ptr<PairBuffer>>(m, "_PairBuffer");  // the base of the pair arrays

  py::class_<PySimulation>(m, "Simulation", R"doc(
A densus simulation.

Simulation(scene=None, set=None, out=None, threads=1, quiet=True, restart=None, overwrite=False)

scene: a scene file (TOML), or a dict of keys, {"particles.count": 200} or {"particles": {"count": 200}}
  (every key not given takes its default, as in a file; scenes/README.md lists them).
set: overrides applied after the scene, a dict as above or "section.key=value" strings (`densus run --set`).
out: the directory run() writes (run.h5, restart.h5, run.xdmf, summary.json); default a new temporary one
  (removed again if nothing was written). A directory that holds a run is refused unless overwrite=True.
threads: worker threads (0: all cores), for the steps taken here and for run().
restart: a run directory (or its run.h5 / restart.h5) to continue from with run(), as `densus run --restart`.

In memory: prepare(), step(n), run_until(strain=..., steps=...) advance the simulation without writing
anything; particles and pairs give numpy views of its components. run() goes on to the scene's own end
(run.steps, run.strain or the stopping rule) exactly as `densus run`, writing every output, and returns
the summary; the simulation has ended then.)doc")
      .def(py::init<const py::object&, const py::object&, const py::object&, int, bool, const py::object&, bool>(),
           py::arg("scene") = py::none(), py::arg("set") = py::none(), py::arg("out") = py::none(),
           py::arg("threads") = 1, py::arg("quiet") = true, py::arg("restart") = py::none(),
           py::arg("overwrite") = false)
      .def("prepare", &PySimulation::prepare,
           "The particles, the confinement and the start of the shear with its first observation row: the state "
           "`densus run` starts shearing from. Nothing is written.")
      .def("step", &PySimulation::step, py::arg("n") = 1,
           "n time steps of the current phase, in memory (the particles are made first if needed).")
      .def("run_until", &PySimulation::run_until, py::arg("strain") = py::none(), py::arg("steps") = py::none(),
           "Shear steps in memory until the strain reaches `strain` or the shear step count `steps`; with neither, "
           "until the scene's own end (run.steps, run.strain or the stopping rule of run.target_mu_err). Prepares "
           "first if needed. Returns what stopped it: 'strain', 'steps' or 'end'.")
      .def("run", &PySimulation::run,
           "On to the scene's own end as `densus run` (from the state reached, or from the start), writing run.h5, "
           "restart.h5, run.xdmf and summary.json into `out`; returns the summary. Ctrl-C stops it cleanly "
           "(status 'interrupted') and raises KeyboardInterrupt.")
      .def("summary", &PySimulation::summary,
           "The summary.json of the run so far as a dict (status 'running' until the scene's end; after run(), "
           "the run's own summary.json).")
      .def_property_readonly(
          "particles", [](py::object self) { return self.cast<PySimulation&>().particles(self); },
          "Read-only views of the particle components (position, velocity, angular_velocity, force, torque: (N, 3); "
          "radius, mass, inertia, id, body: (N,)), in the simulation's current order (match rows by id). They "
          "follow every later step.")
      .def_property_readonly(
          "pairs", [](py::object self) { return self.cast<PySimulation&>().pairs(self); },
          "Read-only views of the pair table (i, j and every field of ecs/components/pair_fields.hpp, one row per pair, "
          "i < j as particle rows): the pairs of the moment they are read (the list changes with the "
          "neighbours; read it again after stepping).")
      .def_property_readonly("observables", &PySimulation::observables,
                             "The observables recorded so far: {name: array} with step and time (copies).")
      .def_property_readonly("N", [](const PySimulation& s) { return s.world().p.size(); }, "Number of spheres.")
      .def_property_readonly("step_count", [](const PySimulation& s) { return s.world().step; },
                             "Steps of the current phase (shear steps once sheared).")
      .def_property_readonly("time", [](const PySimulation& s) { return s.world().time; })
      .def_property_readonly("strain", [](const PySimulation& s) { return s.world().strain; })
      .def_property_readonly("dt", [](const PySimulation& s) { return s.world().dt; })
      .def_property_readonly("phase", [](const PySimulation& s) {
        return std::string(s.world().phase == Phase::shear ? "shear" : "prepare");
      })
      .def_property_readonly(
          "box",
          [](const PySimulation& s) {
            const World& w = s.world();
            const double H = w.box.sheared() ? w.box.Ly : w.plates[1].y - w.plates[0].y;
            return py::make_tuple(w.box.Lx, H, w.box.Lz);
          },
          "(L_x, H, L_z): the plate gap H (or the Lees-Edwards cell's L_y).")
      .def_property_readonly("out", &PySimulation::out, "The directory run() writes.")
      .def_property_readonly("scene_toml", &PySimulation::scene_toml,
                             "The resolved scene (every default filled in), as run.h5 stores it.")
      .def_property_readonly("finished", &PySimulation::finished,
                             "Whether the scene's own end is reached (or run() has ended).");
}
