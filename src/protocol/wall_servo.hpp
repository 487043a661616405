// Servo-controlled wall (PFC, MODEL (38)): a proportional controller on the wall's normal stress.
// Pure function of the measured state; the stage driver applies the speed to the wall.
#pragma once
#include <algorithm>

namespace crumble {

struct ServoParams {
  double target;     // Pa, compressive positive
  double alpha;      // (0, 1]: relaxation factor of the gain (0.5 in PFC)
  double max_speed;  // m/s, cap on |v|
};

// Inward speed of the wall (m/s, positive towards the specimen):
// v = G (sigma_target - sigma), G = alpha A / (Kn Nc dt), capped at max_speed.
// The gain makes one step's wall motion change the wall force by alpha times the stress error
// (Nc contacts of stiffness Kn against area A), so alpha < 1 cannot overshoot.
// With no contact (Nc = 0) the wall moves at the cap towards (or away from) the target.
inline double servo_speed(const ServoParams& p, double sigma, double area, double Kn, int Nc,
                          double dt) {
  const double error = p.target - sigma;
  if (Nc == 0) return error > 0.0 ? p.max_speed : error < 0.0 ? -p.max_speed : 0.0;
  const double G = p.alpha * area / (Kn * double(Nc) * dt);
  return std::clamp(G * error, -p.max_speed, p.max_speed);
}

}  // namespace crumble
