// What every pore network build is checked for before a run uses it: the explicit drag's stiffness against
// the time step, and the factorisation's outcome. Plain functions of the network, its solver report and
// the particles' data; the run (ecs/pore_flow_build.cpp) turns a failed check into its error.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "ecs/components/particles.hpp"
#include "flow/pore_network.hpp"
#include "flow/pressure_solver.hpp"

namespace densus {

// The explicit update of a sphere's drag alone diverges beyond dt D = 2 (v' = v (1 - dt D)), but D here is
// the sphere's own pores only: neighbours sharing those pores stiffen the coupled drag, and the measured
// limit on this estimate is about 0.4 (bench/results/pore_flow.md, "Stability of the explicit coupling":
// 0.36 and 0.42 ran, 0.43, 0.84 and 1.68 diverged within 10-40 steps).
inline constexpr double drag_stiffness_limit = 0.4;

struct DragStiffness {
  double max_dt_D = 0;    // max over free spheres of dt D / m
  std::size_t worst = 0;  // the sphere (index) where it is reached
};
// Drag rate D of each sphere from its pores, each treated as closed but for its own throats: a pore's
// pressure answers a unit vertex velocity u with p = u . v / sum K, whose force is u p, so D = sum over the
// sphere's pores of |v|^2 / sum K. pore_vertices: 4 per pore, the particle index (negative: a plate); body:
// Body of each particle (glued ones are not checked).
DragStiffness drag_stiffness(const PoreNetwork& net, std::span<const int32_t> pore_vertices,
                             std::span<const double> mass, std::span<const uint8_t> body, double dt);

// Empty when the factorisation can be used as it is; else what went wrong, for the run's error ("could not
// be factorised ...") or warning ("was not positive definite ...").
std::string factorisation_failure(const SolverReport& s);
std::string factorisation_fallback(const SolverReport& s);

}  // namespace densus
