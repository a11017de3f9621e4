#include "flow/network_checks.hpp"

#include <cstdio>
#include <vector>

namespace densus {

DragStiffness drag_stiffness(const PoreNetwork& net, std::span<const int32_t> pore_vertices,
                             std::span<const double> mass, std::span<const uint8_t> body, double dt) {
  std::vector<double> ksum(net.size(), 0.0), D(mass.size(), 0.0);
  for (std::size_t t = 0; t < net.conductance.size(); ++t) {
    ksum[std::size_t(net.throat_a[t])] += net.conductance[t];
    ksum[std::size_t(net.throat_b[t])] += net.conductance[t];
  }
  for (std::size_t r = 0; r < net.size(); ++r)
    for (std::size_t k = 0; k < 4; ++k) {
      const int32_t q = pore_vertices[4 * r + k];
      if (q >= 0 && ksum[r] > 0) D[std::size_t(q)] += norm2(net.force_vec[r][k]) / ksum[r];
    }
  DragStiffness s;
  for (std::size_t q = 0; q < D.size(); ++q)
    if (body[q] == uint8_t(Body::free) && dt * D[q] / mass[q] > s.max_dt_D) {
      s.max_dt_D = dt * D[q] / mass[q];
      s.worst = q;
    }
  return s;
}

std::string factorisation_failure(const SolverReport& s) {
  if (s.ok) return {};
  return "could not be factorised (first failure at unknown " + std::to_string(s.failed_row) +
         ", also with LDLt and diagonal shifts up to 1e-2 of its largest entry): no pore pressure can be "
         "trusted. A part of the network has no imposed pressure or its throats are closed: check "
         "fluid.top / fluid.bottom, or raise fluid.conductance_floor";
}

std::string factorisation_fallback(const SolverReport& s) {
  if (!s.ok || s.failed_row < 0) return {};
  char text[256];
  std::snprintf(text, sizeof text,
                "was not positive definite (first failure at unknown %lld); accepted as %s with a relative "
                "diagonal shift of %.3g; every solve on it is checked",
                (long long)s.failed_row, s.method.c_str(), s.relative_shift);
  return text;
}

}  // namespace densus
