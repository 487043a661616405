// The state of two balls that a pair law (contact or bond) needs at one step.
#pragma once
#include "core/vec.hpp"

namespace crumble {

// Positions at step n, velocities and spins at the half step n-1/2 (leapfrog, SPEC 1).
struct PairKinematics {
  Vec3 xi, xj;  // m
  Vec3 vi, vj;  // m/s
  Vec3 wi, wj;  // rad/s
  double Ri, Rj;  // m
};

}  // namespace crumble
