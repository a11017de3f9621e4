// run.h5: H5MD 1.1 layout (particles, observables, parameters) plus /restart, an external link to
// restart.h5:/restart beside it: the complete state of the last snapshot, from which `densus run --restart`
// continues bit-identically. restart.h5 is replaced atomically at each snapshot (h5::AtomicFile), after
// run.h5 has been flushed up to that snapshot, so a run killed at any moment leaves a restart state that is
// a complete snapshot and whose frames and observables run.h5 holds.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "ecs/io/h5.hpp"
#include "ecs/access.hpp"
#include "ecs/settings.hpp"
#include "ecs/world.hpp"

namespace densus {

struct Observables;
struct World;

// What the restart state reads: every state component (ecs/io/restart_state.hpp).
using StateView =
    View<Reads<key::particle_table, key::box, key::lees_edwards, key::plates, key::clock, key::neighbour_reference,
               key::pair_table, key::wall_table, key::energy, key::fluid::network, key::fluid::next_network>,
         Writes<key::run_restart>>;
// A snapshot: the particle and fluid frames, and the restart state.
using SnapshotView =
    View<Reads<key::particle_table, key::box, key::lees_edwards, key::plates, key::clock, key::neighbour_reference,
               key::pair_table, key::wall_table, key::energy, key::fluid::network, key::fluid::next_network,
               If<coupled, key::fluid::pressure>, If<coupled, key::fluid::volume>>,
         Writes<key::run_particles, key::run_restart>>;
// A /pairs frame: the rows pair_rows took, the exported fields of the table, and the end of the step's box.
using PairsFrameView =
    View<Reads<key::pairs::rows, key::pair_table, key::box, key::plates, key::clock>, Writes<key::run_pairs>>;

class RunFile {
 public:
  // Creates path, writes /h5md and /parameters (the resolved scene as TOML and as attributes).
  RunFile(const std::string& path, const std::string& scene_toml, const std::string& scene_name);
  // Observations are buffered and written at the next flush, so between flushes the file is not
  // touched: a run killed at any point leaves run.h5 as consistent as its last flush.
  void observe(const std::string& name, int64_t step, double time, double value);
  // Particle frames, the fluid frame /fluid/NNNNNN (coupled runs) and /restart (written at the next flush too).
  void snapshot(SnapshotView v);
  // The /restart state alone (restart.h5; run.h5 flushed first): between snapshots, so that a killed run
  // loses little (ecs/simulation.cpp), and at an interruption during the preparation (no frame then).
  void save_state(StateView v);
  // Per-pair microstructure of the interacting pairs (contact or active lubrication) as /pairs/NNNNNN.
  void pairs_frame(PairsFrameView v);
  // A continued run: /history with the restart point (attributes restart_step, restart_strain, restart_time,
  // physics_changed, run_changed, previous_run: the earlier leg's run.h5 relative to this file, and
  // previous_run_absolute) and /history/previous, an external link to that run.h5's root: its frames, pairs and
  // observables (and, through its own /history, those of the legs before it) read from this file.
  void link_history(const std::string& previous_run, int64_t step, double strain, double time,
                    const std::string& physics_changed, const std::string& run_changed);
  void flush();
  void close();  // flush and a checked close (throws on a write error)
  const std::string& path() const { return path_; }

 private:
  std::string path_, restart_path_;
  h5::Handle file_;
  std::map<std::string, h5::Series> observables_;
  std::map<std::string, h5::Series> frames_;
  struct Pending {
    std::string name;
    int64_t step;
    double time;
    double value;
  };
  std::vector<Pending> pending_;
  void write_state(StateView v);
  std::size_t pending_bytes() const;
  std::size_t last_state_bytes_ = 0;  // restart.h5 on disk after the last state (the space check's measure)
  long pair_frames_ = 0, fluid_frames_ = 0;
};

// What a restart needs besides the world: the scene text and the observables history.
struct RestartData {
  double dt = 0;
  std::map<std::string, std::vector<double>> observables;  // name -> values up to the snapshot step
  std::vector<int64_t> observed_steps;
  std::vector<double> observed_times;
};

// What `--restart ARG` names: the output directory, its run.h5 or its restart.h5 (or a run.h5 of an older
// densus with /restart inside it).
struct RestartFiles {
  std::string run;    // run.h5: scene and observables
  std::string state;  // the file holding the /restart group
};
// Throws SceneError saying what is wrong: nothing at ARG, a directory without run.h5, a restart.h5 without its
// run.h5, a file that is not HDF5 or not a densus run (no /parameters scene).
RestartFiles find_restart(const std::string& arg);

std::string read_scene_toml(const std::string& arg);  // a run.h5, or anything find_restart accepts

// Where the restart state of ARG stands (its /restart attributes). Throws SceneError when there is no state: a
// missing restart.h5 (with what run.h5 says of it: frames written, so it was not copied; or none) or a state file
// without /restart.
struct RestartPoint {
  RestartFiles files;
  Phase phase = Phase::prepare;
  int64_t step = 0;  // of the phase (shear steps in the shear)
  double strain = 0, time = 0;
};
RestartPoint read_restart_point(const std::string& arg);
// Fills the world from /restart and returns the history recorded up to that state.
RestartData load_restart(const std::string& arg, World& w);

}  // namespace densus
