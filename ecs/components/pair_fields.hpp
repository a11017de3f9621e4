// The per-pair fields, declared once. Everything that handles pairs follows from this table: the
// members of Pairs and their resize, the state carried across a neighbour rebuild (rebuild_pairs), the
// /restart write and read, the /pairs export, and the component names the schedule checks.
//   X(name, type, width, keep, exported, restart, lub_only, doc)
// width:    values per pair (lub_coef holds 4)
// keep:     carried over when the pair survives a neighbour rebuild (history a force law integrates)
// exported: written in /pairs frames (rows of the interacting pairs)
// restart:  saved in /restart (state the next step reads before writing it)
// lub_only: sized only when the scene enables lubrication (empty otherwise; exported as zeros)
// Pairs are stored with i < j sorted by (i, j); every vector is "on i", j gets the opposite force.
#pragma once

#define DENSUS_PAIR_FIELDS(X)                                                                                   \
  X(spring, Vec3, 1, true, false, true, false, "tangential contact force on i (incremental, objective)")        \
  X(branch, Vec3, 1, true, true, true, false, "l = x_j - x_i (minimum image); last normal l/|l|")               \
  X(gap, double, 1, true, true, true, false, "surface gap h")                                                   \
  X(f_contact, Vec3, 1, true, true, true, false, "contact force on i")                                          \
  X(t_contact_i, Vec3, 1, true, false, true, false, "contact torque on i")                                      \
  X(t_contact_j, Vec3, 1, true, false, true, false, "contact torque on j")                                      \
  X(contact, uint8_t, 1, true, true, true, false, "1 while h < eps")                                            \
  X(image_vx, double, 1, false, false, false, false, "Lees-Edwards: x velocity of j's image minus j's")         \
  X(slip_work, double, 1, false, true, false, false, "Coulomb slip dissipation of this step's spring update (J)") \
  X(edge, uint8_t, 1, false, false, true, true, "1: lubricated pair (triangulation edge, or any with cut-off)") \
  X(lub_fn, double, 1, true, false, true, true, "Maxwell normal force state (> 0 repulsive)")                   \
  X(f_lub_normal, Vec3, 1, true, true, false, true, "normal lubrication force on i")                            \
  X(f_lub_shear, Vec3, 1, true, true, false, true, "shear lubrication force on i")                              \
  X(t_lub_i, Vec3, 1, true, false, false, true, "lubrication torque on i (shear, rolling, twisting)")           \
  X(t_lub_j, Vec3, 1, true, false, false, true, "lubrication torque on j")                                      \
  X(lub_coef, double, 4, false, false, false, true, "nu_n, nu_s, nu_r, nu_t of this step")                      \
  X(lub_rate, double, 1, false, false, false, true, "largest viscous rate lambda_p of the pair")              \
  X(lub_power, double, 1, false, true, false, true, "power of the lubrication forces and torques on the pair")
