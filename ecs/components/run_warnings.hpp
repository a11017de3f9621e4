// Run-time warnings: a quantity past its warning level but inside the guard's hard stop
// (ecs/systems/guards.cpp). The run goes on with the same dynamics; the first crossing of each kind is said
// once in the log and every one is listed in summary.json ("run_warnings"), with the largest overlap the
// guards saw ("overlap_max"), so a run that ends "ok" with overlaps of a quarter radius says so.
// Not part of the restart state: a continued run reports what happened after its restart.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace densus {

struct RunWarning {
  std::string kind;        // "overlap"
  std::string phase;       // "preparation" or "shear"
  int64_t step = -1;       // step of the phase
  int64_t particle = -1;   // particle id, or the pair's first particle id
  int64_t other = -1;      // the pair's second id (-2 bottom, -3 top plate; -1 not a pair)
  double value = 0;        // e.g. delta/a
  double level = 0;        // the warning level it passed
  std::string message;     // the sentence of the log
};

struct RunHealth {
  std::vector<RunWarning> warnings;  // the first crossing of each kind
  std::size_t said = 0;              // warnings already written to the log
  RunWarning overlap_max;            // largest delta/a seen on a guard step (kind "overlap"; step -1: none)
  // A warning of this kind was recorded already (each kind is recorded once).
  bool recorded(const std::string& kind) const {
    for (const RunWarning& w : warnings)
      if (w.kind == kind) return true;
    return false;
  }
};

}  // namespace densus
