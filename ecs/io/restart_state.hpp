// The run state: what a step needs from the steps before it, saved in restart.h5:/restart (ecs/io/snapshot.cpp
// write_state) and read back by ecs/io/restart.cpp. One table: each state component with the names it is saved
// under (datasets or attributes of /restart) and when it is saved. The schedule's read check takes its
// component list from here (state_components), and a test compares the table with the restart files of
// dry, lubricated, coupled and Lees-Edwards runs, both ways, so the table cannot drift from what is saved.
// Everything else in World is derived (rebuilt after a restart) or a record of the run (observables, timers,
// counters, warnings), not state.
#pragma once
#include <string_view>
#include <vector>

#include "ecs/settings.hpp"

namespace densus {

struct StateComponent {
  std::string_view component;               // as the systems name it ("particles.pos", "pairs.spring", ...)
  std::vector<std::string_view> saved;      // its names in /restart; empty: rebuilt from other state at load
  bool (*when)(const Settings&) = nullptr;  // saved only in runs where this holds (null: every run)
  bool in_flight = false;                   // saved only while it exists (a lagged network build under way)
  bool applies(const Settings& s) const { return !when || when(s); }
};

// Every state component, the pair fields flagged `restart` in ecs/components/pair_fields.hpp included.
const std::vector<StateComponent>& restart_state();

}  // namespace densus
