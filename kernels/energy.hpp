// Energy budget of a run (docs/model.md section 11): work of the plates = dissipation + change of kinetic and
// elastic energy. The pieces, each exact for the discrete force law of kernels/contact.hpp:
//  - elastic energy of a contact: the normal spring F_n = k_n (eps - h) stores k_n (eps - h)^2 / 2 (F_n is
//    its -dE/dh, k_n the pair's constant stiffness, eps = roughness * mean radius), the incremental
//    tangential spring |s|^2 / (2 k_s), k_s = stiffness_ratio * k_n; sphere-plate contacts alike
//    (k_n = kn_over_r * 2 a, eps = roughness * a);
//  - Coulomb slip dissipation per pair and step: slip_dissipation (kernels/contact.hpp), plus the energy
//    of a spring thrown away when its contact opens;
//  - the films' work: the power of the lubrication forces and torques at the step's mean velocities.
// The leapfrog identity 1/2 m (v+^2 - v-^2) = F . (v+ + v-)/2 dt closes the books with the kinetic
// energy taken as the mean of the two half steps around the force instant (ecs/systems/energy.cpp).
#pragma once
#include <cstdint>
#include <span>

#include "ecs/components/plates.hpp"
#include "kernels/contact.hpp"

namespace densus {

// Elastic energy of the pairs in contact (contact == 1 at this step's evaluation).
double pair_elastic_energy(const ContactParams& par, std::span<const uint32_t> pi, std::span<const uint32_t> pj,
                           std::span<const double> radius, std::span<const double> gap, std::span<const Vec3> spring,
                           std::span<const uint8_t> contact);

// Elastic energy of the sphere-plate contacts of the free spheres.
double wall_elastic_energy(const ContactParams& par, std::span<const double> radius, std::span<const uint8_t> body,
                           const WallContacts& walls);

// Sum of v in a fixed order of fixed chunks: the same bits on any thread count.
double ordered_sum(std::span<const double> v);

}  // namespace densus
