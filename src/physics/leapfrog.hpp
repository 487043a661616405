// The leapfrog update of a free ball (SPEC 1) with local damping, and the ball's terms of the
// energy ledger (SPEC 7) over [n-1, n]:
//   v(n+1/2) = v(n-1/2) + dt / m (F + F_body + Fd),   Fd = local_damping(alpha, F + F_body, v(n-1/2)),
//   dx = dt v(n-1/2) (the move over [n-1, n]),
//   damping work booked trapezoidally: 1/2 (Fd(n-1) + Fd(n)) . dx,  body work F_body . dx,
//   kinetic energy at step n: 1/2 m v(n-1/2) . v(n+1/2),
// and the same for the spin with the moment, the applied moment and the moment of inertia.
// Written over lanes (core/lanes.hpp) as the pair kernels: T = double for one ball, Lane2 or
// Lane4 for consecutive balls, the same bits (the engine's two- and four-lane runs agree,
// tests/golden/test_determinism.cpp). The sums over balls stay with the caller, which adds
// each ball's terms in ball order.
#pragma once
#include "core/lanes.hpp"
#include "physics/damping_local.hpp"

namespace crumble {

template <class T>
struct FreeBall {
  V3<T> v, w;            // m/s, rad/s: in at n-1/2, out at n+1/2
  V3<T> f_book, m_book;  // N, N m: in the damping of the last step, out this step's
  // This ball's ledger terms (J): damping work (to subtract), body work, kinetic energy; t for
  // translation, r for rotation.
  T damping_t, body_t, kinetic_t, damping_r, body_r, kinetic_r;
};

// f, t: pair and wall force and moment; f_body: applied force plus weight; m_applied: applied
// moment; inv_m, inv_I: of the integrated (density-scaled) inertia; rotation: false when
// nothing can make the ball spin (w, m_book and the r terms are then left alone).
template <class T>
inline void integrate_free(FreeBall<T>& b, const V3<T>& f, const V3<T>& t, const V3<T>& f_body,
                           const V3<T>& m_applied, T inv_m, T inv_I, double alpha, double dt,
                           bool rotation) {
  const V3<T> dx = T(dt) * b.v;  // displacement over [n-1, n]
  const V3<T> F = f + f_body;
  const V3<T> Fd = local_damping(T(alpha), F, b.v);
  b.damping_t = T(0.5) * dot(b.f_book + Fd, dx);
  b.f_book = Fd;
  b.body_t = dot(f_body, dx);
  const V3<T> v_new = b.v + (T(dt) * inv_m) * (F + Fd);
  b.kinetic_t = T(0.5) * dot(b.v, v_new) / inv_m;
  b.v = v_new;
  if (!rotation) return;
  const V3<T> dtheta = T(dt) * b.w;
  const V3<T> M = t + m_applied;
  const V3<T> Md = local_damping(T(alpha), M, b.w);
  b.damping_r = T(0.5) * dot(b.m_book + Md, dtheta);
  b.m_book = Md;
  b.body_r = dot(m_applied, dtheta);
  const V3<T> w_new = b.w + (T(dt) * inv_I) * (M + Md);
  b.kinetic_r = T(0.5) * dot(b.w, w_new) / inv_I;
  b.w = w_new;
}

}  // namespace crumble
