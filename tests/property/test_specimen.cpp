// Properties of the specimen generator (MODEL section 4): the HCP template, the seeded generator and its
// rotations, the PSD sampler, the exo-sphere packing and the agglomerate replacement.
#include <Eigen/LU>  // determinant
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "specimen/hcp_template.hpp"
#include "specimen/random.hpp"
#include "specimen/specimen.hpp"

namespace crumble {
namespace {

SpecimenSpec paper_spec(double box, int agglomerates, double removed) {
  SpecimenSpec s;
  s.box = {box, box, box};
  s.agglomerates = agglomerates;
  s.void_ratio = 0.429;
  s.psd.diameter = {2.8e-3, 5.0e-3};  // the default: uniform by count
  s.psd.passing = {0.0, 1.0};
  s.psd.by = PsdSpec::By::count;
  s.removed_fraction = removed;
  return s;
}

// Empty if the template for r is a valid 57-ball HCP agglomerate, else what is wrong.
std::string template_errors(const AgglomerateTemplate& t, double r) {
  if (t.sites.size() != 57 || t.touching.size() != 228) return "wrong site or pair count";
  // Rounding of r times an O(1) lattice vector: far below 1e-12 relative.
  const double eps = 1.0e-12 * r;
  int centre = 0;
  std::vector<int> degree(t.sites.size(), 0);
  std::vector<std::pair<int, int>> touching;
  for (std::size_t a = 0; a < t.sites.size(); ++a) {
    if (t.sites[a].norm() <= eps) ++centre;
    if (t.sites[a].norm() > 4.0 * r * (1.0 + 1.0e-9)) return "site beyond R - r = 4 r";
    for (std::size_t b = a + 1; b < t.sites.size(); ++b) {
      const double d = (t.sites[b] - t.sites[a]).norm();
      if (d < 2.0 * r - eps) return "two balls overlap";
      if (d <= 2.0 * r + eps) {
        touching.emplace_back(static_cast<int>(a), static_cast<int>(b));
        ++degree[a];
        ++degree[b];
      }
    }
  }
  if (centre != 1) return "no single centre site";
  if (touching != t.touching) return "touching list differs from brute force";
  // Close packing: the centre ball has the 12 neighbours of both FCC and HCP, no ball more.
  if (*std::max_element(degree.begin(), degree.end()) != 12) return "coordination is not 12";
  return "";
}

TEST(HcpTemplate, LayersAboveAndBelowTheCentreCoincideInPlan) {
  // ABA stacking (HCP, not the ABC of FCC): every site of layer +1 has a twin in layer -1.
  const double r = 1.0;
  const AgglomerateTemplate t = hcp_template(r);
  const double layer = 2.0 * std::sqrt(6.0) / 3.0 * r;
  int twins = 0, upper = 0;
  for (const Vec3& a : t.sites) {
    if (std::abs(a.z() - layer) > 1e-12) continue;  // rounding of r * O(1) values
    ++upper;
    for (const Vec3& b : t.sites) {
      if ((b - Vec3(a.x(), a.y(), -a.z())).norm() < 1e-12) ++twins;  // same rounding
    }
  }
  EXPECT_GT(upper, 0);
  EXPECT_EQ(twins, upper);
}

RC_GTEST_PROP(HcpTemplate, Has57SitesAnd228TouchingPairsForAnyRadius, ()) {
  const int k = *rc::gen::inRange(0, 1000001);
  const double r = 1.0e-5 * std::pow(1.0e3, k / 1.0e6);  // log-uniform in [1e-5, 1e-2] m
  const AgglomerateTemplate t = hcp_template(r);
  const std::string err = template_errors(t, r);
  RC_ASSERT(err == "");
}

TEST(Rng, UniformIsOnTheDyadicGridOfHalfOpenUnitInterval) {
  Rng rng(7);
  for (int n = 0; n < 100000; ++n) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ASSERT_EQ(std::ldexp(u, 53), std::floor(std::ldexp(u, 53)));  // a multiple of 2^-53
  }
}

TEST(Rng, BelowIsInRangeAndUnbiased) {
  // Chi-square over 7 bins, 70,000 draws, fixed seed: the 0.999 quantile with 6 degrees of
  // freedom is 22.46, so a fair generator fails this with probability 1e-3 for a random seed.
  Rng rng(11);
  std::vector<int> count(7, 0);
  const int draws = 70000;
  for (int n = 0; n < draws; ++n) {
    const std::uint64_t k = rng.below(7);
    ASSERT_LT(k, 7u);
    ++count[k];
  }
  double chi2 = 0.0;
  for (int c : count) chi2 += sq(c - draws / 7.0) / (draws / 7.0);
  EXPECT_LT(chi2, 22.46);
  EXPECT_THROW(rng.below(0), std::invalid_argument);
}

RC_GTEST_PROP(RandomRotation, IsProperOrthonormalAndKeepsTheTemplateAPacking, ()) {
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  Rng rng(seed);
  const Eigen::Matrix3d Q = random_rotation(rng);
  // Entries are 3-term sums of products of unit-quaternion components: rounding ~1e-16 each.
  RC_ASSERT((Q.transpose() * Q - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-14);
  RC_ASSERT(std::abs(Q.determinant() - 1.0) < 1e-14);
  const double r = 1.0e-3;
  AgglomerateTemplate t = hcp_template(r);
  for (Vec3& s : t.sites) s = Vec3(0.01, 0.02, 0.03) + Q * s;  // rotated, then translated
  for (Vec3& s : t.sites) s -= Vec3(0.01, 0.02, 0.03);
  const std::string err = template_errors(t, r);
  RC_ASSERT(err == "");
}

TEST(RandomRotation, MomentsMatchTheHaarMeasure) {
  // Uniform on SO(3): each entry has mean 0 and mean square 1/3 (a coordinate of a uniform unit
  // vector), and E[tr(Q)^2] = 1 (the rotation representation is irreducible). Bounds are 5
  // standard errors for n = 40,000 (sd 0.577, 0.298 and ~1.0 respectively).
  Rng rng(2024);
  const int n = 40000;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero(), mean_sq = Eigen::Matrix3d::Zero();
  double trace_sq = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d Q = random_rotation(rng);
    mean += Q / n;
    mean_sq += Q.cwiseProduct(Q) / n;
    trace_sq += sq(Q.trace()) / n;
  }
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5 * 0.577 / std::sqrt(n));
  EXPECT_LT((mean_sq.array() - 1.0 / 3.0).abs().maxCoeff(), 5 * 0.298 / std::sqrt(n));
  EXPECT_NEAR(trace_sq, 1.0, 5 * 1.0 / std::sqrt(n));
}

TEST(DiameterSampler, MassTableIsReproducedByMassWeightedSamples) {
  // Two segments, mass passing 0 -> 0.3 -> 1 at D = 1, 2, 4 mm.
  PsdSpec psd;
  psd.diameter = {1e-3, 2e-3, 4e-3};
  psd.passing = {0.0, 0.3, 1.0};
  psd.by = PsdSpec::By::mass;
  const DiameterSampler sampler(psd);
  Rng rng(5);
  const int n = 200000;
  double m_all = 0, m_all_sq = 0, m_below_2 = 0, m_below_3 = 0;
  int count_below_2 = 0;
  for (int k = 0; k < n; ++k) {
    const double D = sampler.draw(rng);
    ASSERT_GE(D, 1e-3);
    ASSERT_LE(D, 4e-3);
    const double m = D * D * D;
    m_all += m;
    m_all_sq += m * m;
    if (D < 2e-3) {
      m_below_2 += m;
      ++count_below_2;
    }
    if (D < 3e-3) m_below_3 += m;
  }
  // Ratio estimates of a mass fraction: standard error <= 0.5 / sqrt(n_eff) with the
  // effective sample size of mass weights; the bound is 5 of them.
  const double n_eff = m_all * m_all / m_all_sq;
  const double tol = 5 * 0.5 / std::sqrt(n_eff);
  EXPECT_NEAR(m_below_2 / m_all, 0.3, tol);
  EXPECT_NEAR(m_below_3 / m_all, 0.3 + 0.7 * 0.5, tol);  // linear within the upper segment
  // Count fraction below 2 mm from the count density s D^-3: w = s/2 (Da^-2 - Db^-2).
  const double w1 = 0.3 / 1.0 / 2 * (1.0 - 1.0 / 4.0), w2 = 0.7 / 2.0 / 2 * (1.0 / 4 - 1.0 / 16);
  EXPECT_NEAR(count_below_2 / double(n), w1 / (w1 + w2), 5 * 0.5 / std::sqrt(n));  // 5 s.e.
}

TEST(DiameterSampler, CountTableIsInvertedLinearly) {
  PsdSpec psd;
  psd.diameter = {2.8e-3, 5.0e-3};
  psd.passing = {0.0, 1.0};
  const DiameterSampler sampler(psd);
  Rng a(9), b(9);
  for (int k = 0; k < 1000; ++k) {
    const double u = b.uniform();
    EXPECT_EQ(sampler.draw(a), 2.8e-3 + u * (5.0e-3 - 2.8e-3));  // same expression, same bits
  }
}

// ---- the specimen ----------------------------------------------------------------------

// Empty if s is a valid specimen for spec (MODEL section 4), else the first problem found.
std::string specimen_errors(const SpecimenSpec& spec, const Specimen& s) {
  const ExoPacking& exo = s.exo;
  const std::size_t N = static_cast<std::size_t>(spec.agglomerates);
  const Vec3 L(spec.box[0], spec.box[1], spec.box[2]);
  if (exo.centre.size() != N || exo.radius.size() != N) return "wrong number of exo-spheres";
  const std::size_t per = 57 - static_cast<std::size_t>(std::lround(spec.removed_fraction * 57));
  if (s.x.size() != N * per || s.r.size() != s.x.size() || s.agglomerate.size() != s.x.size())
    return "wrong number of balls";
  double v_solid = 0.0, r_min = exo.radius[0];
  for (std::size_t a = 0; a < N; ++a) {
    v_solid += 4.0 / 3.0 * std::numbers::pi * std::pow(exo.radius[a], 3);
    r_min = std::min(r_min, exo.radius[a]);
    for (int k = 0; k < 3; ++k) {  // rigid walls: centre at least R from each wall
      if (exo.centre[a][k] < exo.radius[a] || exo.centre[a][k] > L[k] - exo.radius[a])
        return "exo-sphere through a wall";
    }
  }
  // Summation-order rounding only.
  if (std::abs(L.prod() / v_solid - 1.0 - exo.void_ratio) > 1e-12) return "void ratio misreported";
  // MODEL (34) scales the drawn sizes to the target exactly: what is left is the cube root's
  // and the two volume sums' rounding, a few ulp each on (1 + e0) (1e-12 is far above them).
  if (std::abs(exo.void_ratio - spec.void_ratio) > 1e-12 * (1.0 + spec.void_ratio))
    return "void ratio off target";

  // Balls: agglomerate by agglomerate, r = R / 5, within the agglomerate's sphere, and wholly
  // inside the box ("inside": x - r >= 0 and x + r <= L on every axis, up to the template's
  // cut tolerance 1e-9 on 4 r plus rounding, hence 1e-8 r).
  std::vector<std::pair<Index, Index>> bonds;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const std::size_t a = i / per;
    const double r = s.r[i];
    if (s.agglomerate[i] != static_cast<Index>(a)) return "ball in the wrong agglomerate";
    if (r != exo.radius[a] / 5.0) return "ball radius is not R / 5";
    if ((s.x[i] - exo.centre[a]).norm() > 4.0 * r * (1.0 + 1e-9)) return "ball outside its R";
    for (int k = 0; k < 3; ++k) {
      if (s.x[i][k] - r < -1e-8 * r || s.x[i][k] + r > L[k] + 1e-8 * r) return "ball outside";
    }
    // Every pair of the same agglomerate at centre distance 2 r (tolerance 1e-6, MODEL (31)).
    for (std::size_t j = i + 1; j < s.x.size() && j / per == a; ++j) {
      if (std::abs((s.x[j] - s.x[i]).norm() - 2.0 * r) <= 1e-6 * 2.0 * r)
        bonds.emplace_back(static_cast<Index>(i), static_cast<Index>(j));
    }
  }
  if (bonds != s.bonds) return "bonds are not exactly the touching intra-agglomerate pairs";

  // Exo overlaps by brute force, and the packing at rest: at a constrained minimum of
  // E = 1/2 sum U^2 the net push g = sum U n on a sphere vanishes along every free axis and
  // points into the wall on an axis where the sphere rests on one (KKT conditions). Tolerance
  // 10 z times the packing's rest criterion (1e-7 r_min per sweep), since the sphere and its
  // neighbours each moved by less than that during the last sweep.
  double sum = 0.0, max = 0.0;
  int count = 0;
  std::vector<Vec3> g(N, Vec3::Zero());
  std::vector<int> z(N, 0);
  for (std::size_t a = 0; a < N; ++a) {
    for (std::size_t b = a + 1; b < N; ++b) {
      const Vec3 d = exo.centre[a] - exo.centre[b];
      const double U = exo.radius[a] + exo.radius[b] - d.norm();
      if (U <= 0.0) continue;
      const double rel = U / std::min(exo.radius[a], exo.radius[b]);
      sum += rel;
      max = std::max(max, rel);
      ++count;
      g[a] += U * d.normalized();
      g[b] -= U * d.normalized();
      ++z[a];
      ++z[b];
    }
  }
  if (std::abs(max - exo.max_overlap) > 1e-12 ||  // rounding of the same subtraction
      std::abs(sum / std::max(count, 1) - exo.mean_overlap) > 1e-12)
    return "exo overlaps misreported";
  for (std::size_t a = 0; a < N; ++a) {
    const double tol = 10.0 * z[a] * 1e-7 * r_min;
    for (int k = 0; k < 3; ++k) {
      const bool low = exo.centre[a][k] == exo.radius[a];
      const bool high = exo.centre[a][k] == L[k] - exo.radius[a];
      if ((!low && g[a][k] < -tol) || (!high && g[a][k] > tol)) return "packing not at rest";
    }
  }

  // Largest overlap between balls of different agglomerates, over neighbouring agglomerates.
  double m = 0.0, m_rel = 0.0;
  for (std::size_t a = 0; a < N; ++a) {
    for (std::size_t b = a + 1; b < N; ++b) {
      if ((exo.centre[a] - exo.centre[b]).norm() >= exo.radius[a] + exo.radius[b]) continue;
      for (std::size_t i = a * per; i < (a + 1) * per; ++i) {
        for (std::size_t j = b * per; j < (b + 1) * per; ++j) {
          const double U = s.r[i] + s.r[j] - (s.x[j] - s.x[i]).norm();
          m = std::max(m, U);
          m_rel = std::max(m_rel, U / std::min(s.r[i], s.r[j]));
        }
      }
    }
  }
  if (m != s.max_ball_overlap || m_rel != s.max_ball_overlap_rel)  // same expressions
    return "inter-agglomerate ball overlap misreported";
  return "";
}

RC_GTEST_PROP(Specimen, SmallSpecimenIsValidForAnySeed, ()) {
  // 40 agglomerates in a 12 mm cube with the paper's PSD (scale factor ~0.97).
  const auto seed = *rc::gen::arbitrary<std::uint64_t>();
  const double removed = *rc::gen::element(0.0, 0.1, 0.25);
  const SpecimenSpec spec = paper_spec(0.012, 40, removed);
  const Specimen s = build_specimen(spec, seed);
  const std::string err = specimen_errors(spec, s);
  RC_ASSERT(err == "");
}

TEST(Specimen, SameSeedGivesTheSameBitsAndAnotherSeedDoesNot) {
  const SpecimenSpec spec = paper_spec(0.012, 40, 0.1);
  const Specimen a = build_specimen(spec, 42), b = build_specimen(spec, 42);
  const Specimen c = build_specimen(spec, 43);
  ASSERT_EQ(a.x.size(), 40u * 51u);
  EXPECT_EQ(a.x, b.x);  // Eigen vectors compare every coordinate with ==
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.bonds, b.bonds);
  EXPECT_EQ(a.exo.centre, b.exo.centre);
  EXPECT_EQ(a.exo.iterations, b.exo.iterations);
  EXPECT_EQ(a.max_ball_overlap, b.max_ball_overlap);
  EXPECT_NE(a.x, c.x);
  EXPECT_NE(a.exo.radius, c.exo.radius);
}

TEST(Specimen, RejectsABoxTooSmallForItsSpheres) {
  // One sphere of volume (3 mm)^3 / 1.429 has a diameter of 3.3 mm > 3 mm.
  EXPECT_THROW(build_specimen(paper_spec(0.003, 1, 0.1), 1), std::invalid_argument);
  EXPECT_THROW(build_specimen(paper_spec(0.012, 0, 0.1), 1), std::invalid_argument);
}

// Mean and variance of the bond count of one agglomerate with m of its n balls removed
// uniformly at random: a touching pair survives when both balls stay, P(t given balls stay)
// = prod_{q<t} (n - m - q) / (n - q); pairs of pairs share 1 ball (3 balls) or none (4).
std::pair<double, double> bond_count_moments(int m) {
  const AgglomerateTemplate t = hcp_template(1.0);
  const int n = static_cast<int>(t.sites.size()), E = static_cast<int>(t.touching.size());
  auto stay = [&](int balls) {
    double p = 1.0;
    for (int q = 0; q < balls; ++q) p *= double(n - m - q) / (n - q);
    return p;
  };
  std::vector<int> deg(n, 0);
  for (const auto& [a, b] : t.touching) ++deg[a], ++deg[b];
  double sharing = 0.0;  // ordered pairs of distinct touching pairs sharing a ball
  for (int d : deg) sharing += double(d) * (d - 1);
  const double mean = E * stay(2);
  const double second = E * stay(2) + sharing * stay(3) + (double(E) * (E - 1) - sharing) * stay(4);
  return {mean, second - mean * mean};
}

TEST(PaperSpecimen, CountsScaleFactorAndBondsMatchTheirDistributions) {
  const SpecimenSpec spec = paper_spec(0.030, 562, 0.10);
  const auto t0 = std::chrono::steady_clock::now();
  const Specimen s = build_specimen(spec, 1);
  const std::chrono::duration<double> seconds = std::chrono::steady_clock::now() - t0;
  ASSERT_EQ(s.exo.centre.size(), 562u);
  ASSERT_EQ(s.x.size(), 28662u);  // 562 x (57 - 6)
  EXPECT_EQ(specimen_errors(spec, s), "");

  // Bond count: sum of 562 independent agglomerates; 5 standard deviations.
  const auto [mean, var] = bond_count_moments(6);
  EXPECT_NEAR(double(s.bonds.size()), 562 * mean, 5 * std::sqrt(562 * var));

  // Scale factor: c^3 = (V_box / (1 + e0)) / (N pi/6 mean(D^3)) for D uniform on [a, b]; the
  // sample mean of D^3 has relative s.e. sd(D^3) / (E[D^3] sqrt(N)), c one third of it; 5 s.e.
  const double a = 2.8e-3, b = 5.0e-3;
  const double ED3 = (std::pow(b, 4) - std::pow(a, 4)) / (4 * (b - a));
  const double ED6 = (std::pow(b, 7) - std::pow(a, 7)) / (7 * (b - a));
  const double c = std::cbrt(2.7e-5 / 1.429 / (562 * std::numbers::pi / 6 * ED3));
  const double rel_se = std::sqrt((ED6 - ED3 * ED3) / 562) / ED3 / 3;
  EXPECT_NEAR(s.exo.scale_factor, c, 5 * rel_se * c);

  std::printf("paper specimen: %zu balls, %zu bonds (expected %.1f +- %.1f), scale factor %.6f "
              "(expected %.6f), void ratio %.12f, exo overlap mean %.4f max %.4f (of the smaller "
              "R), %d sweeps, max inter-agglomerate ball overlap %.3e m = %.3f r, %.2f s\n",
              s.x.size(), s.bonds.size(), 562 * mean, std::sqrt(562 * var), s.exo.scale_factor, c,
              s.exo.void_ratio, s.exo.mean_overlap, s.exo.max_overlap, s.exo.iterations,
              s.max_ball_overlap, s.max_ball_overlap_rel, seconds.count());
}

}  // namespace
}  // namespace crumble
