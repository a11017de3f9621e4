#include "kernels/contact.hpp"

#include "ecs/components/particles.hpp"

#include "kernels/grain.hpp"

namespace densus {
namespace {

// The contact law for one pair (docs/model.md section 2), written for the throughput of the pair loop
// (bench/RESULTS.md, "Kernel throughput" and "Vectorised contact kernel"). It is branch-free: both
// the continuing-contact and the new-contact springs are formed and one is selected, the Coulomb cap
// is a selected factor (x 1 when not sliding, an exact product), so the loop over a block of pairs
// (law_block below) vectorises. The selects pick exactly the value the branches computed: same bits.
// The square roots and divisions, whose latency chains set the cost of a pair, are shared:
//  - one division gives both 1/d (the unit normal) and 1/(a_i + a_j) (the pair stiffness);
//  - the mid-step normal m/|m| (m = n_old + n) and the frame rotation share |m|: for unit n_old
//    and n, |m|^2 = 2 (1 + n_old.n), so the 1/(1 + c) of the minimal rotation is 2/|m|^2; and the
//    Cayley factor 1/(1 + t^2) of the spin about the normal, t = q/|m|, is |m|^2/(|m|^2 + q^2):
//    one more division gives 1/|m| and 1/(|m|^2 + q^2).
// The forms are exact (no approximate reciprocal), but they round differently from the textbook
// sequence of vec3.hpp's rotate_a_to_b and rotate_small.
struct LawIn {
  Vec3 l, dv, wi, wj, spring, normal;  // branch, v_j - v_i (+ image jump), spins, state of the last step
  double d, h, ri, rj;                 // |l|, gap h = d - a_i - a_j (< eps: the pair touches)
  bool was;                            // in contact at the last step (spring and normal hold its state)
};
struct LawOut {
  Vec3 spring, normal, f, ti, tj;
  double slip;  // Coulomb slip dissipation of the step (slip_dissipation, kernels/contact.hpp)
};

inline Vec3 select(bool c, const Vec3& a, const Vec3& b) { return {c ? a.x : b.x, c ? a.y : b.y, c ? a.z : b.z}; }

// The unit normal l/|l| of branch l (d = |l|, S = a_i + a_j) as the law forms it: x = 1/(d S) is shared
// with the pair stiffness. The pair loop stores no normal: the law rebuilds the last step's from the last
// step's branch with this same expression, so it has the bits of the normal that step computed.
struct UnitNormal {
  Vec3 n;
  double x;  // 1/(d S)
};
[[gnu::always_inline]] inline UnitNormal unit_normal(const Vec3& l, double d, double S) {
  const double x = 1 / (d * S);
  return {l * (x * S), x};
}

[[gnu::always_inline]] inline LawOut contact_law(const ContactParams& par, const LawIn& in) {
  const double ri = in.ri, rj = in.rj, d = in.d, h = in.h;
  const double S = ri + rj;
  const double eps = par.roughness * 0.5 * S;
  const UnitNormal un = unit_normal(in.l, d, S);
  const double x = un.x;
  const Vec3 n = un.n;
  const double kn = par.kn_over_r * 2 * ri * rj * (x * d);
  const double fn = kn * (eps - h);
  const double bi = ri + 0.5 * h, bj = rj + 0.5 * h;
  // Continuing contact. Leapfrog: vi, vj, wi, wj are the mid-step values that moved the pair from
  // t - dt to t, so the slip and the twist of that step are taken about the mid-step normal; with it a
  // rigid rotation gives zero slip to second order in dt (first order with the end-of-step normal).
  // A new contact takes n itself as the old normal here (a finite, discarded value: no 0/0 in its lane).
  const Vec3 no = select(in.was, in.normal, n);
  const Vec3 m = no + n;
  const double m2 = dot(m, m);
  const double sm = std::sqrt(m2);
  const Vec3 wsum = in.wi + in.wj;
  const double q = 0.25 * par.dt * dot(wsum, m);  // t = theta/2 = q/|m|, theta = dt/2 (wi + wj).nm
  const double A = m2 + q * q;
  const double y = 1 / (sm * A);
  const double r = y * A;  // 1/|m|
  // Carry the spring with the frame: the minimal rotation n_old -> n (Rodrigues with k = n_old x n,
  // 1/(1 + c) = 2 r^2), then the mean spin of the pair about n (Cayley: cos = (1 - t^2)/(1 + t^2),
  // sin = 2 t/(1 + t^2)), then the projection onto the tangent plane (round-off only).
  const Vec3 k = cross(no, n);
  const double c = dot(no, n);
  const Vec3& so = in.spring;
  Vec3 s = so * c + cross(k, so) + k * (dot(k, so) * (2 * r * r));
  const double t = q * r, cay = y * sm * m2;  // 1/(1 + t^2) = m2 / A
  const double cs = (1 - t * t) * cay, sn = 2 * t * cay;
  s = s * cs + cross(n, s) * sn + n * (dot(n, s) * (1 - cs));
  // A new contact starts from a zero spring about its own normal.
  const Vec3 nm = select(in.was, m * r, n);
  Vec3 spring = select(in.was, s - n * dot(s, n), Vec3{});
  // Slip velocity of j's contact point relative to i's, in the current tangent plane.
  const Vec3 vrel = in.dv - cross(in.wi * bi + in.wj * bj, nm);
  const Vec3 vt = vrel - n * dot(vrel, n);
  const Vec3 s0 = spring;
  spring += vt * (par.ks_ratio * kn * par.dt);
  const double cap = par.tan_phi * fn;
  const double s2 = dot(spring, spring);
  const bool slide = s2 > cap * cap;
  const Vec3 trial = spring;
  // Both are computed in every lane (an operation under a condition would keep the loop scalar on SSE2).
  const double cut = cap / std::sqrt(s2);
  spring *= slide ? cut : 1.0;  // x 1 is exact: the same bits as no scaling
  const double dissipated = slip_dissipation(s0, trial, spring, par.ks_ratio * kn);
  LawOut out;
  out.slip = slide ? dissipated : 0.0;
  out.spring = spring;
  out.normal = n;
  out.f = spring - n * fn;
  const Vec3 tq = cross(n, spring);
  out.ti = tq * bi;
  out.tj = tq * bj;
  return out;
}

// A block of pairs in contact, structure of arrays: the pair loop copies each touching pair's inputs
// into a lane, the law runs over all lanes in one vectorised loop, and the outputs are scattered back.
// Lanes past the filled count hold an earlier pair's inputs (or the finite start values): computed, not written.
constexpr int lanes = 16;
// Software prefetch of j's rows, pairs ahead; only for pair lists past the L2 cache (N = 8000: 29 000 pairs,
// -3 % per pair; N = 64000: -15 %; at N = 1000 it only adds instructions).
constexpr std::size_t prefetch_distance = 16, prefetch_min_pairs = 16384;
struct Block {
  double lx[lanes], ly[lanes], lz[lanes], d[lanes], h[lanes], ri[lanes], rj[lanes];
  double dvx[lanes], dvy[lanes], dvz[lanes], wix[lanes], wiy[lanes], wiz[lanes], wjx[lanes], wjy[lanes], wjz[lanes];
  double sx[lanes], sy[lanes], sz[lanes], lox[lanes], loy[lanes], loz[lanes], was[lanes];  // lo: last step's branch
  double fx[lanes], fy[lanes], fz[lanes], tix[lanes], tiy[lanes], tiz[lanes], tjx[lanes], tjy[lanes], tjz[lanes];
  double slip[lanes];
  uint32_t pair[lanes];
};

// The law over every lane (in place: the spring is overwritten with the new state). The last step's normal
// comes from the last step's branch (unit_normal: its bits; a new contact's lane holds this step's branch,
// whose normal the law discards). Compiled
// for three instruction sets and chosen at load time by the CPU (GCC function multiversioning): 2, 4 or
// 8 lanes per instruction. Every operation is an IEEE-rounded add, multiply, divide or square root, and
// the file is compiled without contraction into fused multiply-adds (CMakeLists.txt), so all three give
// the same bits.
// Sanitizer builds keep the one portable version (an ifunc resolver runs before the sanitizer's runtime is up).
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define DENSUS_LAW_CLONES
#else
#define DENSUS_LAW_CLONES [[gnu::target_clones("avx512f", "avx2", "default")]]
#endif
DENSUS_LAW_CLONES void law_block(const ContactParams& par_in, Block& b) {
  const ContactParams par = par_in;  // a local copy: no aliasing with the block for the vectoriser
  for (int q = 0; q < lanes; ++q) {
    const Vec3 lo{b.lox[q], b.loy[q], b.loz[q]};
    const Vec3 no = unit_normal(lo, std::sqrt(dot(lo, lo)), b.ri[q] + b.rj[q]).n;
    const LawIn in{{b.lx[q], b.ly[q], b.lz[q]},
                   {b.dvx[q], b.dvy[q], b.dvz[q]},
                   {b.wix[q], b.wiy[q], b.wiz[q]},
                   {b.wjx[q], b.wjy[q], b.wjz[q]},
                   {b.sx[q], b.sy[q], b.sz[q]},
                   no,
                   b.d[q],
                   b.h[q],
                   b.ri[q],
                   b.rj[q],
                   b.was[q] != 0};
    const LawOut o = contact_law(par, in);
    b.sx[q] = o.spring.x, b.sy[q] = o.spring.y, b.sz[q] = o.spring.z;
    b.fx[q] = o.f.x, b.fy[q] = o.f.y, b.fz[q] = o.f.z;
    b.tix[q] = o.ti.x, b.tiy[q] = o.ti.y, b.tiz[q] = o.ti.z;
    b.tjx[q] = o.tj.x, b.tjy[q] = o.tj.y, b.tjz[q] = o.tj.z;
    b.slip[q] = o.slip;
  }
}

void put(double* x, double* y, double* z, int q, const Vec3& v) { x[q] = v.x, y[q] = v.y, z[q] = v.z; }

// Raw pointers of one call's arrays, read into locals: the uint8_t stores of the contact flags may alias
// anything, and through the spans they would make the compiler reload every base pointer after each one.
struct PairArrays {
  const Vec3 *pos, *vel, *omega;
  const double* radius;
  const uint8_t* body;
  const uint32_t *i, *j;
  Vec3 *spring, *branch, *force, *torque_i, *torque_j;
  double *gap, *image_vx, *slip_work;  // slip_work: null when not recorded
  uint8_t* contact;
  bool prefetch;  // the list is long enough for the prefetch to pay (prefetch_min_pairs): selects the loop
};

// The block's results to their pairs (the first `used` lanes). The arrays come by value and are read into
// locals, so the flag stores (uint8_t may alias anything) do not force a reload of every pointer.
void scatter(const Block& b, int used, const PairArrays a) {
  Vec3 *spring = a.spring, *force = a.force, *ti = a.torque_i, *tj = a.torque_j;
  double* slip_work = a.slip_work;
  uint8_t* contact = a.contact;
  for (int q = 0; q < used; ++q) {
    const uint32_t k = b.pair[q];
    spring[k] = {b.sx[q], b.sy[q], b.sz[q]};
    force[k] = {b.fx[q], b.fy[q], b.fz[q]};
    ti[k] = {b.tix[q], b.tiy[q], b.tiz[q]};
    tj[k] = {b.tjx[q], b.tjy[q], b.tjz[q]};
    contact[k] = 1;
    if (slip_work) slip_work[k] = b.slip[q];
  }
}

// Pairs [begin, end): the branch, gap and opening of every pair here; the law of the touching ones in blocks.
// Sheared: the Lees-Edwards cell. The plate cell's loop is compiled apart with Ly = 0 known, so its
// minimum image and pair loop carry none of the sheared images' work (fewer instructions per pair);
// likewise the loop without the prefetch (short lists).
template <bool Sheared, bool Prefetch>
void contact_chunk(Box box, const ContactParams par, const PairArrays a, std::size_t begin, std::size_t end) {
  if constexpr (!Sheared) box.Ly = 0;  // it is 0 already (sheared() is Ly > 0): now the compiler knows it
  Block b{};
  for (int q = 0; q < lanes; ++q) b.d[q] = b.ri[q] = b.rj[q] = 1;  // no 1/0 in a lane never filled
  int used = 0;
  const double half_roughness = par.roughness * 0.5;  // eps = roughness 0.5 (a_i + a_j), as in contact_law
  constexpr bool sheared = Sheared;
  for (std::size_t k = begin; k < end; ++k) {
    const uint32_t pi = a.i[k], pj = a.j[k];
    if (Prefetch && k + prefetch_distance < end) {  // j's rows are scattered (i's are sequential): ask for them early
      const uint32_t pf = a.j[k + prefetch_distance];
      __builtin_prefetch(a.pos + pf);
      __builtin_prefetch(a.vel + pf);
      __builtin_prefetch(a.omega + pf);
    }
    const Vec3 raw = a.pos[pj] - a.pos[pi];
    const Vec3 l = box.min_image(raw);
    const double ri = a.radius[pi], rj = a.radius[pj];
    const double d = std::sqrt(dot(l, l));
    const double h = d - ri - rj;
    a.gap[k] = h;
    const bool was = a.contact[k] != 0;
    double jump = 0;
    if constexpr (sheared) {  // Lees-Edwards: j's image moves with the sheared cell it lies in
      jump = box.image_vx(raw);
      a.image_vx[k] = jump;
    }
    // Both glued to the same plate: they move rigidly together, no force acts between them.
    const bool glued = a.body[pi] != uint8_t(Body::free) && a.body[pi] == a.body[pj];
    if (!glued && h < half_roughness * (ri + rj)) {
      const int q = used++;
      Vec3 dv = a.vel[pj] - a.vel[pi];
      if constexpr (sheared) dv.x += jump;
      put(b.lx, b.ly, b.lz, q, l);
      put(b.dvx, b.dvy, b.dvz, q, dv);
      put(b.wix, b.wiy, b.wiz, q, a.omega[pi]);
      put(b.wjx, b.wjy, b.wjz, q, a.omega[pj]);
      put(b.sx, b.sy, b.sz, q, a.spring[k]);
      put(b.lox, b.loy, b.loz, q, was ? a.branch[k] : l);  // read before this step's branch overwrites it
      a.branch[k] = l;
      b.d[q] = d, b.h[q] = h, b.ri[q] = ri, b.rj[q] = rj, b.was[q] = was;
      b.pair[q] = uint32_t(k);
      if (used == lanes) {
        law_block(par, b);
        scatter(b, used, a);
        used = 0;
      }
      continue;
    }
    a.branch[k] = l;
    double slip = 0;
    if (was) {
      // The contact opened (or both spheres were glued to one plate): the spring's stored energy is lost.
      const double ks = par.ks_ratio * pair_stiffness(par.kn_over_r, ri, rj);
      if (ks > 0) slip = dot(a.spring[k], a.spring[k]) / (2 * ks);
      a.contact[k] = 0;
      const Vec3 zero{};  // four plain stores (a chained assignment reloads each value through the aliasing stores)
      a.spring[k] = zero, a.force[k] = zero, a.torque_i[k] = zero, a.torque_j[k] = zero;
    }
    if (a.slip_work) a.slip_work[k] = slip;
  }
  if (used > 0) {
    law_block(par, b);
    scatter(b, used, a);
  }
}

}  // namespace

void ContactEvaluator::operator()(const Vec3& l, double ri, double rj, const Vec3& vi, const Vec3& vj, const Vec3& wi,
                                  const Vec3& wj, Vec3& spring, Vec3& normal, uint8_t& contact, double& gap, Vec3& f,
                                  Vec3& ti, Vec3& tj) const {
  const double d = std::sqrt(dot(l, l));
  gap = d - ri - rj;
  if (gap < par.roughness * 0.5 * (ri + rj)) {
    const LawOut o = contact_law(par, {l, vj - vi, wi, wj, spring, normal, d, gap, ri, rj, contact != 0});
    spring = o.spring;
    normal = o.normal;
    f = o.f;
    ti = o.ti;
    tj = o.tj;
    contact = 1;
  } else {
    contact = 0;
    spring = f = ti = tj = {};
  }
}

void contact_forces(const Box& box, const ContactParams& par, std::span<const Vec3> pos, std::span<const Vec3> vel,
                    std::span<const Vec3> omega, std::span<const double> radius, std::span<const uint8_t> body,
                    const ContactPairSpans& p) {
  const PairArrays a{pos.data(),
                     vel.data(),
                     omega.data(),
                     radius.data(),
                     body.data(),
                     p.i.data(),
                     p.j.data(),
                     p.spring.data(),
                     p.branch.data(),
                     p.force.data(),
                     p.torque_i.data(),
                     p.torque_j.data(),
                     p.gap.data(),
                     p.image_vx.data(),
                     p.slip_work.empty() ? nullptr : p.slip_work.data(),
                     p.contact.data(),
                     p.i.size() >= prefetch_min_pairs};
  parallel_ranges(p.i.size(), pair_grain_for(p.i.size()), [&](std::size_t begin, std::size_t end) {
    if (box.sheared())
      a.prefetch ? contact_chunk<true, true>(box, par, a, begin, end)
                 : contact_chunk<true, false>(box, par, a, begin, end);
    else
      a.prefetch ? contact_chunk<false, true>(box, par, a, begin, end)
                 : contact_chunk<false, false>(box, par, a, begin, end);
  });
}

}  // namespace densus
