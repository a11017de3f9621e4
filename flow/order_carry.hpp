// The fill-reducing elimination order of the pressure matrix, carried from one network build to the next
// (docs/pore_flow.md section 3.3). At N = 1000 METIS's nested dissection is half of a factorisation (22 of
// 42 ms), and a rebuild's triangulation keeps about nine pores in ten: a pore with the same four spheres as
// one of the last network takes that pore's place in its order, a new pore the place just after its earliest
// ordered neighbour, and CHOLMOD analyses and factorises with that order (CHOLMOD_GIVEN, then its own
// postordering). When the carried order's fill (nonzeros of L per unknown) exceeds the last METIS order's by
// more than a tolerance, METIS orders again. Reusing a symbolic analysis across refactorisations is what
// Caulk, Catalano & Chareyre (2020, Comput. Phys. Commun. 248, "Accelerating Yade's poromechanical coupling
// with matrix factorization reuse, parallel task management, and GPU computing") do for a fixed mesh; here the
// mesh changes, so the order is carried by pore identity instead.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace densus {

using PoreKey = std::array<int32_t, 4>;  // a pore's four vertices (particles in id order, -1/-2 the plates), sorted

struct PoreOrder {
  std::vector<PoreKey> key;    // per unknown of the network
  std::vector<int32_t> order;   // the factor's elimination order: order[k] is the unknown eliminated k-th (empty:
                                // nothing to carry)
  std::vector<int32_t> parent;  // its elimination tree: parent[k] is the position of k's parent (-1: a root)
  double fill = 0;             // its factor's nonzeros of L per unknown

};

// The elimination tree of the matrix with lower-triangle entries (row, col) in the order `order` (positions).
std::vector<int32_t> elimination_tree(std::span<const int32_t> order, std::span<const int32_t> row,
                                      std::span<const int32_t> col);

// The order of a new network's unknowns (their keys; the lower-triangle entries row >= col of its matrix give
// the neighbours) carried from `prev`: a permutation of 0..key.size()-1, a function of its arguments alone.
std::vector<int32_t> carried_order(const PoreOrder& prev, std::span<const PoreKey> key, std::span<const int32_t> row,
                                   std::span<const int32_t> col);

}  // namespace densus
