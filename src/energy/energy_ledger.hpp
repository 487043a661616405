// The energy ledger of MODEL section 7 (paper Eq. 4, made exact). Works and dissipations are sums since
// the stage started; stored terms are values now, their changes taken against the values at the
// stage start. Each term is booked by the engine on the line where it happens.
//
// Time centring (leapfrog): the kinetic energy at step n is E_k(n) = 1/2 m v(n-1/2).v(n+1/2),
// and every work over the interval [n-1, n] is booked trapezoidally, 1/2 (F(n-1) + F(n)).dx.
// Then E_k(n) - E_k(n-1) equals the trapezoidal work of all forces on the balls exactly, and for
// linear springs the trapezoidal work equals minus the change of stored energy exactly: the
// residual measures only what the discretisation of contact onset, slip, rotation and breakage
// leaves (second order in dt; see validation/).
#pragma once

namespace crumble {

struct EnergyLedger {
  // [output] energy. Off, the step books only the inputs (boundary, body) and the kinetic
  // energy, which the divergence test needs, and history.csv leaves the energy columns empty.
  bool on = true;
  // Cumulative since the stage started, J.
  double boundary = 0.0;          // work of walls and of prescribed (fixed) balls on the rest
  double body = 0.0;              // work of gravity and of applied loads
  double friction = 0.0;          // slip dissipation
  double damping = 0.0;           // local damping dissipation
  double viscous = 0.0;           // contact dashpot dissipation
  double bond_released = 0.0;     // stored energy of bonds at the step they broke
  // shear-spring energy of contacts that separated while loaded, and that a Hertz-Mindlin
  // spring gives up as its contact shrinks (MODEL (20), (60))
  double contact_released = 0.0;
  // Stored now, J (strain and bond as of the last refresh_stored_energy, kinetic every step).
  double strain = 0.0;   // contacts, ball-ball and ball-wall
  double bond = 0.0;     // intact parallel bonds
  double kinetic = 0.0;  // translation + rotation
  // Stored at the stage start, J.
  double strain0 = 0.0, bond0 = 0.0, kinetic0 = 0.0;

  // MODEL (56): input minus (changes of stored terms plus dissipations).
  double residual() const {
    return boundary + body -
           ((strain - strain0) + (bond - bond0) + (kinetic - kinetic0) + friction + damping +
            viscous + bond_released + contact_released);
  }
  // The paper's E_d: everything the paper's PFC run did not separate, found by subtraction.
  double paper_damping() const { return damping + viscous + bond_released + contact_released + residual(); }

  // Start of a stage: cumulative terms restart at zero, stored terms become the new reference
  // (`on` is kept).
  void restart() {
    boundary = body = friction = damping = viscous = bond_released = contact_released = 0.0;
    strain0 = strain;
    bond0 = bond;
    kinetic0 = kinetic;
  }
};

}  // namespace crumble
