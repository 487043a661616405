// The leapfrog update of a free ball (MODEL (2)-(4)) with local damping, and the ball's terms of the
// energy ledger (MODEL (49)-(53)) over [n-1, n]:
//   v(n+1/2) = v(n-1/2) + dt / m (F + F_body + Fd),   Fd = local_damping(alpha, F + F_body, v(n-1/2)),
//   dx = dt v(n-1/2) (the move over [n-1, n]),
//   damping work booked trapezoidally: 1/2 (Fd(n-1) + Fd(n)) . dx,  body work F_body . dx,
//   kinetic energy at step n: 1/2 m v(n-1/2) . v(n+1/2),
// and the same for the spin with the moment, the applied moment and the moment of inertia.
// Written over the number type T (core/v3.hpp) as the pair laws: T = double for one ball, a lane
// type of src/lanes/ for consecutive balls, the same bits (the engine's lane runs agree,
// tests/golden/test_determinism.cpp). The sums over balls stay with the caller, which adds
// each ball's terms in ball order.
#pragma once
#include "core/v3.hpp"
#include "physics/damping_local.hpp"

namespace crumble {

template <class T>
struct FreeBall {
  V3<T> v, w;            // m/s, rad/s: in at n-1/2, out at n+1/2
  V3<T> f_damping_last, m_damping_last;  // N, N m: local damping force and moment; in the last step's, out this one's
  // This ball's ledger terms (J): damping work (to subtract), body work, kinetic energy; t for
  // translation, r for rotation.
  T damping_t, body_t, kinetic_t, damping_r, body_r, kinetic_r;
};

// One degree of freedom, translation or rotation: u the velocity (or spin) in at n-1/2 and out
// at n+1/2, book the damping force (moment) of the last step and out this step's, G the load
// before damping (pair, wall and applied), applied its applied part, inv the inverse inertia.
template <class T>
inline void leapfrog_dof(V3<T>& u, V3<T>& book, T& damping, T& body, T& kinetic, const V3<T>& G,
                         const V3<T>& applied, T inv, double alpha, double dt) {
  const V3<T> du = T(dt) * u;  // displacement (rotation) over [n-1, n]
  const V3<T> Gd = local_damping(T(alpha), G, u);
  damping = T(0.5) * dot(book + Gd, du);
  book = Gd;
  body = dot(applied, du);
  const V3<T> u_new = u + (T(dt) * inv) * (G + Gd);
  kinetic = T(0.5) * dot(u, u_new) / inv;
  u = u_new;
}

// f, t: pair and wall force and moment; f_body: applied force plus weight; m_applied: applied
// moment; inv_m, inv_I: of the integrated (density-scaled) inertia; rotation: false when
// nothing can make the ball spin (w, m_damping_last and the r terms are then left alone).
template <class T>
inline void integrate_free(FreeBall<T>& b, const V3<T>& f, const V3<T>& t, const V3<T>& f_body,
                           const V3<T>& m_applied, T inv_m, T inv_I, double alpha, double dt,
                           bool rotation) {
  leapfrog_dof(b.v, b.f_damping_last, b.damping_t, b.body_t, b.kinetic_t, f + f_body, f_body, inv_m, alpha, dt);
  if (rotation)
    leapfrog_dof(b.w, b.m_damping_last, b.damping_r, b.body_r, b.kinetic_r, t + m_applied, m_applied, inv_I, alpha, dt);
}

}  // namespace crumble
