// The checks advance() makes to stop a diverging run (MODEL section 8), with the tests of
// engine/divergence.hpp, and the text of their messages: what happened, where, and what to change.
#pragma once
#include <string>

#include "engine/divergence.hpp"
#include "engine/scene.hpp"

namespace crumble::divergence {

inline constexpr const char* kLowerDt =
    "lower run.dt_safety (or run.dt), or check stiffnesses, masses and initial overlaps";
inline constexpr const char* kTooSoft =
    "the contacts are too soft for the load or the impact: raise kn, slow the loading "
    "(confining_stress, platen_velocity, servo_max_speed, initial velocities) or lower "
    "run.dt_safety";

// Three significant digits: the numbers of the messages.
std::string num(double v);

// Throws Diverged: "diverged at step N: ball B WHAT (dt = ... s = ... dt_crit); REMEDY".
[[noreturn]] void diverged(const Scene& s, DivergenceCause cause, Index ball,
                           const std::string& what, const char* remedy);

// The first ball whose position, velocity or spin is not finite, or -1 (then it is a wall).
Index first_non_finite(const Scene& s);

// Overlap and wall-crossing tests on the state compute_forces just used (step n); ball-ball
// overlaps only when pairs_too. Throws Diverged.
void check_contacts(const Scene& s, double limit, bool pairs_too);

// The deepest contact overlap now, relative to the smaller radius (of the last compute_forces).
double deepest_overlap(const Scene& s);

}  // namespace crumble::divergence
