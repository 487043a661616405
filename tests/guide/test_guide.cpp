// The numbers of docs/GUIDE.md, checked twice: each answer line of the guide ("Answer KEY:
// VALUE UNIT") and each number quoted along the way against the closed form computed here from
// the model (docs/MODEL.md), and the closed form against a crumble run of the scene. An edit of
// the guide that gets a number wrong, or rewords a checked phrase without this file, fails
// here, and so does a change of the code that moves a result away from what the guide says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "engine/scene_build.hpp"
#include "io/run_output.hpp"
#include "io/scene_toml.hpp"
#include "protocol/stages.hpp"
#include "support/scene_builders.hpp"

using namespace crumble;
using namespace crumble::test;

namespace {

constexpr double kPi = std::numbers::pi;
// The guide prints 4 significant digits: half a unit of the 4th digit is at most 5e-4 relative.
constexpr double kPrinted = 5e-4;

// The number after "Answer KEY: " on the one line of docs/GUIDE.md that starts with it, as printed.
std::string guide_answer_text(const std::string& key) {
  std::ifstream in(CRUMBLE_SOURCE_DIR "/docs/GUIDE.md");
  const std::string tag = "Answer " + key + ": ";
  std::string number = "nan";
  int found = 0;
  for (std::string line; std::getline(in, line);)
    if (line.rfind(tag, 0) == 0) {
      const std::string rest = line.substr(tag.size());
      number = rest.substr(0, rest.find(' '));
      ++found;
    }
  EXPECT_EQ(found, 1) << "lines starting with '" << tag << "' in docs/GUIDE.md";
  return number;
}
double guide_answer(const std::string& key) { return std::stod(guide_answer_text(key)); }

// docs/GUIDE.md with every line break inside a paragraph, and the indentation after it, read
// as one space: a phrase is found however its paragraph is wrapped.
const std::string& guide_text() {
  static const std::string text = [] {
    std::ifstream in(CRUMBLE_SOURCE_DIR "/docs/GUIDE.md");
    std::string out;
    for (std::string line; std::getline(in, line);) {
      const std::size_t first = line.find_first_not_of(' ');
      if (first == std::string::npos) {
        out += '\n';
        continue;
      }
      if (!out.empty() && out.back() != '\n') out += ' ';
      out += line.substr(first);
    }
    return out;
  }();
  return text;
}

bool guide_says(const std::string& phrase) { return guide_text().find(phrase) != std::string::npos; }

// The value of `number` after checking that the guide prints it between `before` and `after`.
double quoted(const std::string& before, const std::string& number, const std::string& after = "") {
  EXPECT_TRUE(guide_says(before + number + after))
      << "docs/GUIDE.md does not say '" << before << number << after << "'";
  return std::stod(number);
}

// Half a unit of the last digit printed in `number` ("1.0891e-5": 5e-10).
double half_last_digit(const std::string& number) {
  const std::size_t e = number.find_first_of("eE");
  const std::string mantissa = number.substr(0, e);
  const int exponent = e == std::string::npos ? 0 : std::stoi(number.substr(e + 1));
  const std::size_t dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : int(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

// The guide prints `number` after `before`, and `value` rounds to it.
void expect_printed(const std::string& before, const std::string& number, double value) {
  // The guide rounds: the value is within half a unit of the last digit it prints.
  EXPECT_NEAR(value, quoted(before, number), half_last_digit(number)) << "'" << before << number << "'";
}

double sphere_mass(double rho, double r) { return rho * 4.0 / 3.0 * kPi * r * r * r; }  // kg

// The paper's parallel bond (Table 1) between balls of radius 0.5 mm: lambda 0.5.
constexpr double kKnBar = 4.0e12, kSigmaC = 1.0e8;  // N/m^3, Pa
constexpr double kRball = 5.0e-4;                   // m
constexpr double kRb = 0.5 * kRball;                // m
constexpr double kA = kPi * kRb * kRb;              // m^2

// scenes/bonded_pair_tension.toml run through its stages, every row kept as the last one.
struct PullRun {
  Simulation sim;
  Row last;
};
const PullRun& pull_run() {
  static const PullRun run = [] {
    const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/bonded_pair_tension.toml");
    PullRun r{build_simulation(spec), {}};
    RunHooks hooks;
    hooks.row = [&](const Simulation&, const Row& row) { r.last = row; };
    run_stages(r.sim, spec, hooks);
    return r;
  }();
  return run;
}

// scenes/two_ball_impact.toml (section 2 of the guide) run through its stages with a row every
// `history_every` steps: per row the stored energies' changes, the residual and the overlap.
struct ImpactRow {
  std::int64_t step;
  double dE_strain, dE_kinetic, residual;  // J
  double overlap;                          // m, R_0 + R_1 - |x_1 - x_0|
};
struct ImpactRun {
  SceneSpec spec;
  Simulation sim;
  std::vector<ImpactRow> rows;
};
ImpactRun impact_run(std::int64_t history_every) {
  const std::string every = "output.history_every=" + std::to_string(history_every);
  const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/two_ball_impact.toml", {every});
  ImpactRun run{spec, build_simulation(spec), {}};
  RunHooks hooks;
  hooks.row = [&](const Simulation& sim, const Row& row) {
    const Scene& s = sim.scene;
    const EnergyLedger& E = row.E;
    run.rows.push_back({row.step, E.strain - E.strain0, E.kinetic - E.kinetic0, E.residual(),
                        s.r[0] + s.r[1] - (s.x[1] - s.x[0]).norm()});
  };
  run_stages(run.sim, spec, hooks);
  return run;
}

}  // namespace

// Section 2: the scene as the guide describes it, the predictions from MODEL (1), (11) and the
// spring's closed forms, and a run with a row every step.
TEST(Guide, HeadOnImpactPredictions) {
  const ImpactRun run = impact_run(1);
  const SceneSpec& spec = run.spec;
  ASSERT_EQ(spec.balls.size(), 2u);
  const BallSpec &a = spec.balls[0], &b = spec.balls[1];
  const double R = a.radius, rho = spec.materials[0].density, kn = spec.materials[0].kn;  // m, kg/m^3, N/m
  EXPECT_EQ(R, quoted("radius R = ", "1", " mm") * 1e-3);
  EXPECT_EQ(b.radius, R);
  EXPECT_EQ(rho, quoted("(density ", "2600", " kg/m^3"));
  EXPECT_EQ(kn, quoted("kn = ", "4e6", " N/m each"));
  const double gap = b.position[0] - a.position[0] - 2.0 * R;  // m
  // The positions are written to 5 digits: their difference rounds within 1e-18 m.
  EXPECT_NEAR(gap, quoted("each), ", "1", " um apart") * 1e-6, 1e-18);
  const double v = quoted("approaching each other at ", "0.1", " m/s each");  // m/s
  EXPECT_EQ(a.velocity[0], v);
  EXPECT_EQ(b.velocity[0], -v);
  EXPECT_EQ(spec.run.local_damping, 0.0);
  ASSERT_TRUE(spec.run.dt.has_value());
  const double dt = *spec.run.dt;  // s
  EXPECT_EQ(dt, quoted("dt fixed at ", "1e-8", " s"));

  const double Kn = in_series(kn, kn);  // N/m
  EXPECT_EQ(Kn, quoted("Kn = 4e6 x 4e6 / 8e6 = ", "2e6", " N/m"));
  const double m = run.sim.scene.mass[0];  // kg, as add_ball computes it
  expect_printed("m = 2600 x 4/3 pi (1e-3)^3 = ", "1.0891e-5", m);
  // MODEL (1) against the code's mass: a few roundings apart.
  EXPECT_NEAR(m, sphere_mass(rho, R), 1e-15 * m);
  const double m_eff = m / 2.0;  // kg
  expect_printed("m* = m/2 = ", "5.445e-6", m_eff);
  EXPECT_EQ(2.0 * v, quoted("closes at ", "0.2", " m/s"));
  const double t0 = gap / (2.0 * v);  // s
  expect_printed("m/s in ", "5e-6", t0);
  EXPECT_EQ(double(std::llround(t0 / dt)), quoted("i.e. at step ", "500"));
  const double t_c = kPi * std::sqrt(m_eff / Kn);  // s
  expect_printed("t_c = pi sqrt(m*/Kn) = ", "5.184e-6", t_c);
  EXPECT_EQ(double(std::llround(t_c / dt)), quoted("s, about ", "518", " steps"));
  expect_printed("v_rel sqrt(m*/Kn) = 0.2 x ", "1.650e-6", std::sqrt(m_eff / Kn));
  const double overlap = 2.0 * v * std::sqrt(m_eff / Kn);  // m
  expect_printed("= 0.2 x 1.650e-6 = ", "3.300e-7", overlap);
  expect_printed("m v^2 = ", "1.089e-7", m * v * v);

  // The run, a row every step.
  std::int64_t first = -1, last = -1, loaded = 0;
  double largest_overlap = 0.0, largest_strain = 0.0;
  for (const ImpactRow& r : run.rows) {
    if (r.dE_strain > 0.0) {
      if (first < 0) first = r.step;
      last = r.step;
      ++loaded;
    }
    largest_overlap = std::max(largest_overlap, r.overlap);
    largest_strain = std::max(largest_strain, r.dE_strain);
  }
  // x(n) = x(0) + n dt v: the gap is 0 at step 500 (no overlap yet) and closed from step 501.
  EXPECT_EQ(double(first), quoted("step ", "501", " is the first with an overlap"));
  EXPECT_EQ(double(first), quoted("loaded from step ", "501", " to step 1018"));
  EXPECT_EQ(double(last), quoted("to step ", "1018", ", 518 rows"));
  EXPECT_EQ(double(loaded), quoted("to step 1018, ", "518", " rows"));
  EXPECT_EQ(loaded, last - first + 1);
  // The spring switches on at a step and off inside one: the count is t_c / dt to 1.
  EXPECT_NEAR(double(loaded), t_c / dt, 1.0);
  expect_printed("= 0.2 x 1.650e-6 = ", "3.300e-7", largest_overlap);
  expect_printed("m v^2 = ", "1.089e-7", largest_strain);
  const double leave = quoted("the balls leave at ", "0.1", " m/s each");
  // The release's work error, 9.4e-13 J of 1.089e-7 J, raises the speed by 4.3e-6 of it.
  EXPECT_NEAR(run.sim.scene.v[0].x(), -leave, 1e-5 * leave);
  EXPECT_NEAR(run.sim.scene.v[1].x(), leave, 1e-5 * leave);
}

// Section 2: what the history of the scene as shipped (a row every 10 steps) shows.
TEST(Guide, HeadOnImpactHistoryRows) {
  const ImpactRun run = impact_run(10);
  EXPECT_EQ(double(run.spec.output.history_every), quoted("a row every ", "10", " steps"));
  std::vector<std::string> columns;
  std::stringstream header(kHistoryHeader);
  for (std::string c; std::getline(header, c, ',');) columns.push_back(c);
  ASSERT_GE(columns.size(), 21u);
  EXPECT_EQ(columns[std::size_t(quoted("Column ", "18", " is `dE_strain`")) - 1], "dE_strain");
  EXPECT_EQ(columns[std::size_t(quoted("and column ", "21", " `dE_kinetic`")) - 1], "dE_kinetic");
  ASSERT_GE(run.rows.size(), 3u);
  EXPECT_TRUE(guide_says("for steps 9, 19, 29, ..."));
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(run.rows[k].step, std::int64_t(9 + 10 * k));

  const double zero_to = quoted("0 up to the row of step ", "499");
  const double loaded_from = quoted("nonzero from the row of step ", "509");
  const double zero_from = quoted("0 again from the row of step ", "1019");
  const double below = quoted("stays below ", "1e-12", " J");  // J
  ImpactRow peak{-1, 0.0, 0.0, 0.0, 0.0};
  bool saw_zero_to = false, saw_loaded_from = false, saw_zero_from = false;
  for (const ImpactRow& r : run.rows) {
    const double n = double(r.step);
    saw_zero_to |= n == zero_to;
    saw_loaded_from |= n == loaded_from;
    saw_zero_from |= n == zero_from;
    if (n <= zero_to || n >= zero_from) {
      EXPECT_EQ(r.dE_strain, 0.0) << "row of step " << r.step;
    } else {
      EXPECT_GT(r.dE_strain, 0.0) << "row of step " << r.step;
      // "0 to rounding while the balls touch": roundings of energies near 1e-7 J over some 500
      // steps (the run's largest is 4e-18 J).
      EXPECT_LT(std::abs(r.residual), 1e-16) << "row of step " << r.step;
    }
    EXPECT_LT(std::abs(r.residual), below) << "row of step " << r.step;
    if (r.dE_strain > peak.dE_strain) peak = r;
  }
  EXPECT_TRUE(saw_zero_to && saw_loaded_from && saw_zero_from);
  EXPECT_EQ(loaded_from, zero_to + 10.0);
  // "rows every 10 steps resolve the 518 steps to +-10": the rows bracket the contact.
  const double steps = quoted("resolve the ", "518", " steps to +-10");
  EXPECT_LE(zero_from - 10.0 - loaded_from, steps);
  EXPECT_GE(zero_from - zero_to, steps);

  EXPECT_EQ(double(peak.step), quoted("(the row of step ", "759", ")"));
  expect_printed("`dE_strain` peaks at ", "1.089e-7", peak.dE_strain);
  // "dE_kinetic falls by as much": E_boundary = 0, so their sum is minus the residual.
  EXPECT_NEAR(peak.dE_kinetic, -peak.dE_strain, below);
  // After the contact nothing but the kinetic energy changed: MODEL (56) is -dE_kinetic exactly.
  const ImpactRow& end = run.rows.back();
  expect_printed("it is minus the ", "9.4e-13", end.dE_kinetic);
  EXPECT_EQ(end.residual, -end.dE_kinetic);
  // And it is the size the leapfrog allows: switching the spring on and off inside a step errs
  // by O((omega dt)^2) of the energy exchanged, omega dt = pi dt / t_c = 0.006 here, so at most
  // (omega dt)^2 E_strain at the peak (3.9e-12 J); an error of first order (6.6e-10) fails.
  const double omega_dt = kPi / 518.4;  // t_c / dt = 518.4 steps (the first test)
  EXPECT_LT(std::abs(end.dE_kinetic), omega_dt * omega_dt * peak.dE_strain);
}

// E1: the contact time of the head-on impact with ball kn doubled, counted as the student does,
// from the history rows with dE_strain > 0.
TEST(Guide, E1ContactTimeWhenKnDoubles) {
  const double m_eff = sphere_mass(2600.0, 1e-3) / 2.0;  // kg
  const double Kn = in_series(8e6, 8e6);                 // N/m
  EXPECT_EQ(Kn, quoted("doubles to Kn = ", "4e6", " N/m"));
  const double t_c = kPi * std::sqrt(m_eff / Kn);        // s
  EXPECT_NEAR(guide_answer("E1"), t_c, kPrinted * t_c);

  const SceneSpec spec = read_scene(CRUMBLE_SOURCE_DIR "/scenes/two_ball_impact.toml",
                                    {"material.glass.kn=8e6", "output.history_every=1"});
  Simulation sim = build_simulation(spec);
  std::int64_t rows_in_contact = 0;
  RunHooks hooks;
  hooks.row = [&](const Simulation&, const Row& row) { rows_in_contact += row.E.strain > 0.0; };
  run_stages(sim, spec, hooks);
  // Contact starts and ends inside a step each: the count is known to 2 steps.
  EXPECT_NEAR(double(rows_in_contact) * sim.scene.dt, t_c, 2.0 * sim.scene.dt);
}

// E2: 25,000 increments of V dt = 1e-9 m bring sigma = kn_bar dUn to sigma_c; the first is
// taken at step 0, so the break is at step 24,999.
TEST(Guide, E2TensileBreakStep) {
  const double V = 0.1, dt = 1e-8;  // m/s, s: the scene's pull speed and time step
  const PullRun& run = pull_run();
  EXPECT_EQ(run.sim.scene.dt, dt);
  EXPECT_EQ(run.sim.scene.v[1].x(), V);
  expect_printed("opens by V dt = ", "1e-9", V * dt);
  expect_printed("opening of sigma_c / kn_bar = ", "2.5e-5", kSigmaC / kKnBar);
  EXPECT_EQ(std::llround(kSigmaC / kKnBar / (V * dt)), 25000);
  EXPECT_TRUE(guide_says("after 25,000 increments"));
  const std::int64_t n = std::llround(kSigmaC / kKnBar / (V * dt)) - 1;
  EXPECT_EQ(guide_answer("E2"), double(n));
  ASSERT_EQ(run.sim.breaks.size(), 1u);
  EXPECT_EQ(run.sim.breaks[0].mode, BreakMode::tensile);
  // 25,000 equal increments summed in floating point may land a hair either side of sigma_c.
  EXPECT_NEAR(double(run.sim.breaks[0].step), double(n), 1.0);
}

// E3: one fragment of D0 = 4 r becomes two of D = 2 r (equal masses): MODEL (46) and (48).
TEST(Guide, E3TwoFragmentBreakageIndices) {
  const double du = 74e-6, D0 = 4.0 * kRball, D = 2.0 * kRball;  // m
  const double linear = (D0 - D) / (D0 - du);
  const double hardin = (std::log10(D0 / du) - std::log10(D / du)) / std::log10(D0 / du);
  EXPECT_NEAR(guide_answer("E3 linear"), linear, kPrinted * linear);
  EXPECT_NEAR(guide_answer("E3 Hardin"), hardin, kPrinted * hardin);
  expect_printed("B_r = (2 - 1) / (2 - 0.074) = 1 / ", "1.926", (D0 - du) / (D0 - D));
  expect_printed("B_p,0 = log10(2 / 0.074) = ", "1.4318", std::log10(D0 / du));
  expect_printed("B_p = log10(1 / 0.074) = ", "1.1308", std::log10(D / du));
  const Row& last = pull_run().last;
  EXPECT_EQ(last.fragments, 2);
  // The run's D0 is taken after step 0, V dt = 1 nm longer: the indices move by ~3e-7.
  const double agree = quoted("the indices agree to ", "1e-6");
  EXPECT_NEAR(last.breakage_index, linear, agree);
  EXPECT_NEAR(last.breakage_index_hardin, hardin, agree);
}

// E4: a bonded pair, ball 0 held, ball 1 free and moving along the bond across a 0.2 mm gap
// (no contact): leapfrog on k = kn_bar A is stable while dt < 2 sqrt(m / k); crumble's dt_crit
// is the smaller of sqrt(m / K_t) and sqrt(I / K_r), MODEL (6)-(7).
TEST(Guide, E4LargestStableStepOfABondedPair) {
  const double m = sphere_mass(2600.0, kRball), I_ball = 0.4 * m * kRball * kRball;
  const double k = kKnBar * kA;                                     // N/m
  const double I_b = kPi * std::pow(kRb, 4) / 4.0, J = 2.0 * I_b;  // m^4
  const double K_r = kKnBar * (J + I_b) + kKnBar * kA * kRball * kRball;  // N m/rad, ks_bar = kn_bar
  const double dt_max = 2.0 * std::sqrt(m / k);
  const double dt_crit = std::min(std::sqrt(m / k), std::sqrt(I_ball / K_r));
  EXPECT_NEAR(guide_answer("E4"), dt_max, kPrinted * dt_max);
  EXPECT_NEAR(guide_answer("E4 dt_crit"), dt_crit, kPrinted * dt_crit);
  expect_printed("k = kn_bar A = 4e12 x pi (2.5e-4)^2 = ", "7.854e5", k);
  expect_printed("m = 2600 x 4/3 pi (5e-4)^3 = ", "1.3614e-6", m);
  expect_printed("the smaller of sqrt(m/K_t) = ", "1.317e-6", std::sqrt(m / k));
  expect_printed("I = 2/5 m r^2 = ", "1.3614e-13", I_ball);
  expect_printed("ks_bar A r^2 = ", "0.2332", K_r);
  expect_printed("stable up to ", "3.45", dt_max / dt_crit);
  const double gap = quoted("(a ", "0.2", " mm gap") * 1e-3;               // m
  const double v = quoted("moving along the bond at ", "0.01", " m/s");  // m/s
  // Decimal lengths in binary: the sum rounds within 1e-18 m.
  EXPECT_NEAR(2.0 * kRball + gap, quoted("the balls ", "1.2", " mm apart") * 1e-3, 1e-18);

  auto pair_at = [&](double dt) {
    SceneSpec s;
    s.path = "<guide E4>";
    s.run.dt = dt;
    s.run.local_damping = 0.0;
    s.materials.push_back(glass(0.5));
    s.bond_materials.push_back({"pb", kKnBar, kKnBar, kSigmaC, kSigmaC, 0.5, true});
    s.balls.push_back(ball({0, 0, 0}, kRball));
    s.balls[0].fixed = Fixity::both;
    s.balls.push_back(ball({2.0 * kRball + gap, 0, 0}, kRball, {v, 0, 0}));
    s.bonds.push_back({0, 1, 0, 0});
    s.stages.push_back(free_stage(20000));
    return build_simulation(s);
  };
  Simulation below = pair_at(0.98 * dt_max);
  // Built from the same sums of MODEL (6): a few roundings apart.
  EXPECT_NEAR(critical_time_step(below.scene), dt_crit, 1e-12 * dt_crit);
  const double x0 = below.scene.x[1].x();
  double swing = 0.0;  // m, largest distance of ball 1 from its start
  for (int n = 0; n < 20000; ++n) {
    step(below);
    swing = std::max(swing, std::abs(below.scene.x[1].x() - x0));
  }
  // Amplitude v / omega = 1.3e-8 m, amplified near the limit by 1 / sqrt(1 - (omega dt / 2)^2)
  // = 5: bounded far below 1 um. An unstable run would have left by ~1e17 times that.
  EXPECT_LT(swing, 1e-6);
  Simulation above = pair_at(1.02 * dt_max);
  EXPECT_THROW(for (int n = 0; n < 20000; ++n) step(above), Diverged);
}

// E5: the pull's energy balance from the last history row: the holding agent's work is the
// bond's energy at failure, sigma_c^2 A / (2 kn_bar), all of it released at the break.
TEST(Guide, E5PullEnergyBalance) {
  const double E_c = kSigmaC * kSigmaC * kA / (2.0 * kKnBar);  // J
  EXPECT_NEAR(guide_answer("E5"), E_c, kPrinted * E_c);
  const double dUn = 0.1 * 1e-8;                       // m, V dt: one increment
  const double E_first = 0.5 * kKnBar * kA * dUn * dUn;  // J, the bond's energy after step 0
  expect_printed("(1/2) kn_bar A (V dt)^2 = ", "3.927e-13", E_first);
  const EnergyLedger& E = pull_run().last.E;
  // The break falls within one increment of 25,000 of the strength: 2 / 25,000 in energy.
  EXPECT_NEAR(E.boundary, E_c, 1e-4 * E_c);
  EXPECT_NEAR(E.bond_released, E_c, 1e-4 * E_c);
  // "Both columns show it to 4 digits": within half a unit of the answer's 4th digit.
  EXPECT_TRUE(guide_says("Both columns show it to 4 digits"));
  EXPECT_NEAR(E.boundary, guide_answer("E5"), half_last_digit(guide_answer_text("E5")));
  EXPECT_NEAR(E.bond_released, guide_answer("E5"), half_last_digit(guide_answer_text("E5")));
  EXPECT_EQ(E.bond, 0.0);
  // dE_bond is minus the first increment's energy: as printed, to half a unit of its last digit,
  const double printed = quoted("minus that first increment's ", "3.927e-13", " J");
  EXPECT_NEAR(E.bond - E.bond0, -printed, half_last_digit("3.927e-13"));
  // and as the closed form, the same spring energy a few roundings apart.
  EXPECT_NEAR(E.bond - E.bond0, -E_first, 1e-9 * E_first);
  EXPECT_EQ(E.friction + E.damping + E.contact_released, 0.0);
  // Rounding of sums of 25,000 terms that reach 2.5e-4 J: ~1e-15 J.
  EXPECT_LT(std::abs(E.residual()), quoted("the residual is below ", "1e-9", " of E_boundary") * E.boundary);
}
