// Fragments, PSD and breakage indices (MODEL section 6, paper Eqs. 1-3): identities over
// generated clusters of bonded balls (HCP lattice blocks, random sites kept, random bonds
// intact, some with unequal radii), rigid motions and reorderings.
#include "breakage/fragments.hpp"
#include "breakage/psd.hpp"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

using namespace crumble;

namespace {

struct Cluster {
  std::vector<Vec3> x;  // m
  std::vector<double> r, m;  // m, kg
  std::vector<Index> bi, bj;
  std::vector<std::uint8_t> intact;
};

Fragments fragments_of(const Cluster& c) {
  return find_fragments(c.x, c.r, c.m, c.bi, c.bj, c.intact);
}

double ball_mass(double r) { return 2600.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r; }  // kg

// HCP site (MODEL (30)): r (2i + ((j+k) mod 2), sqrt(3) (j + (k mod 2)/3), (2 sqrt(6)/3) k).
Vec3 hcp_site(int i, int j, int k, double r) {
  const int jk = ((j + k) % 2 + 2) % 2;
  const int km = (k % 2 + 2) % 2;
  return r * Vec3(2.0 * i + jk, std::sqrt(3.0) * (j + km / 3.0), (2.0 * std::sqrt(6.0) / 3.0) * k);
}

// Bonds between balls [first, end) whose centres are 2 r apart within 1e-6 relative (MODEL (31)).
void bond_touching(Cluster& c, std::size_t first, double r) {
  for (std::size_t a = first; a < c.x.size(); ++a)
    for (std::size_t b = a + 1; b < c.x.size(); ++b)
      if (std::abs((c.x[a] - c.x[b]).norm() - 2.0 * r) <= 1e-6 * 2.0 * r)
        c.bi.push_back(Index(a)), c.bj.push_back(Index(b)), c.intact.push_back(1);
}

// The 57-ball agglomerate template of radius R = 5 r, all bonds intact.
Cluster hcp_template(double r) {
  Cluster c;
  for (int k = -5; k <= 5; ++k)
    for (int j = -5; j <= 5; ++j)
      for (int i = -5; i <= 5; ++i) {
        const Vec3 s = hcp_site(i, j, k, r);
        if (s.norm() <= 4.0 * r * (1.0 + 1e-9))  // |x| <= R - r, the tolerance of MODEL (30)
          c.x.push_back(s), c.r.push_back(r), c.m.push_back(ball_mass(r));
      }
  bond_touching(c, 0, r);
  return c;
}

// 1 to 3 lattice blocks (up to 7 x 5 x 4 sites, ball radius 0.1 to 1 mm, 50 mm apart), sites
// kept and bonds intact with random probabilities; half the blocks get radii varied in
// [0.5 r, r] to exercise the unequal-radius form of D. Every D is >= 0.1 mm > du = 74 um.
rc::Gen<Cluster> gen_cluster() {
  return rc::gen::exec([] {
    Cluster c;
    const int blocks = *rc::gen::inRange(1, 4);
    for (int blk = 0; blk < blocks; ++blk) {
      const double r = 1e-4 * *rc::gen::inRange(1, 11);
      const bool varied = *rc::gen::arbitrary<bool>();
      const int nx = *rc::gen::inRange(1, 8), ny = *rc::gen::inRange(1, 6),
                nz = *rc::gen::inRange(1, 5);
      const int keep_pct = *rc::gen::inRange(50, 101);
      const int intact_pct = *rc::gen::inRange(0, 101);
      const auto draws = *rc::gen::container<std::vector<int>>(
          static_cast<std::size_t>(nx * ny * nz), rc::gen::inRange(0, 100));
      const Vec3 origin(0.05 * blk, 0.0, 0.0);
      const std::size_t first = c.x.size();
      for (int s = 0; s < nx * ny * nz; ++s) {
        if (s > 0 && draws[s] >= keep_pct) continue;
        c.x.push_back(origin + hcp_site(s % nx, (s / nx) % ny, s / (nx * ny), r));
        c.r.push_back(varied ? r * (0.5 + 0.005 * draws[s]) : r);
        c.m.push_back(ball_mass(c.r.back()));
      }
      const std::size_t first_bond = c.bi.size();
      bond_touching(c, first, r);
      const auto states = *rc::gen::container<std::vector<int>>(c.bi.size() - first_bond,
                                                                 rc::gen::inRange(0, 100));
      for (std::size_t b = first_bond; b < c.bi.size(); ++b)
        c.intact[b] = states[b - first_bond] < intact_pct;
    }
    return c;
  });
}

// D straight from its definition: the largest |x_a - x_b| + r_a + r_b, a = b included.
double reference_D(const Cluster& c, const std::vector<Index>& ids) {
  double D = 0.0;
  for (Index a : ids)
    for (Index b : ids) D = std::max(D, (c.x[a] - c.x[b]).norm() + c.r[a] + c.r[b]);
  return D;
}

std::map<Index, std::vector<Index>> members_by_label(const Fragments& f) {
  std::map<Index, std::vector<Index>> out;
  for (std::size_t i = 0; i < f.label.size(); ++i) out[f.label[i]].push_back(static_cast<Index>(i));
  return out;
}

const Fragment& fragment_with_label(const Fragments& f, Index label) {
  const auto it = std::lower_bound(f.list.begin(), f.list.end(), label,
                                   [](const Fragment& g, Index l) { return g.label < l; });
  return *it;
}

// Quantile d(F) of a step PSD: the smallest D[k] with passing[k] >= F.
double quantile(const Psd& psd, double F) {
  const auto it = std::lower_bound(psd.passing.begin(), psd.passing.end(), F);
  return psd.D[static_cast<std::size_t>(it - psd.passing.begin())];
}

// int_0^1 g(d(F), d0(F)) dF, exact for step quantiles: both are constant between the merged
// breakpoints, so each piece is evaluated at its midpoint.
template <class G>
double integrate_quantiles(const Psd& now, const Psd& initial, G g) {
  std::vector<double> cuts{0.0};
  cuts.insert(cuts.end(), now.passing.begin(), now.passing.end());
  cuts.insert(cuts.end(), initial.passing.begin(), initial.passing.end());
  std::sort(cuts.begin(), cuts.end());
  double sum = 0.0;
  for (std::size_t k = 1; k < cuts.size(); ++k) {
    if (cuts[k] == cuts[k - 1]) continue;
    const double F = 0.5 * (cuts[k - 1] + cuts[k]);
    sum += g(quantile(now, F), quantile(initial, F)) * (cuts[k] - cuts[k - 1]);
  }
  return sum;
}

}  // namespace

TEST(Fragments, LoneBallTouchingPairAndTemplate) {
  const double r = 0.4e-3;
  Cluster lone{{Vec3(1, 2, 3)}, {r}, {ball_mass(r)}, {}, {}, {}};
  EXPECT_EQ(fragments_of(lone).list.at(0).D, 2.0 * r);  // r + r is exact

  Cluster pair{{Vec3(0, 0, 0), Vec3(2 * r, 0, 0)}, {r, r}, {1.0, 2.0}, {0}, {1}, {1}};
  const Fragments joined = fragments_of(pair);
  ASSERT_EQ(joined.list.size(), 1u);
  EXPECT_EQ(joined.list[0].D, 4.0 * r);  // 2r + (r + r): every step exact in binary
  EXPECT_EQ(joined.list[0].mass, 3.0);
  pair.intact[0] = 0;
  const Fragments split = fragments_of(pair);
  ASSERT_EQ(split.list.size(), 2u);
  EXPECT_EQ(split.label, (std::vector<Index>{0, 1}));
  EXPECT_EQ(split.list[1].D, 2.0 * r);

  const Cluster t = hcp_template(r);
  ASSERT_EQ(t.x.size(), 57u);
  ASSERT_EQ(t.bi.size(), 228u);
  const Fragments f = fragments_of(t);
  ASSERT_EQ(f.list.size(), 1u);
  EXPECT_EQ(f.list[0].balls, 57);
  EXPECT_NEAR(f.list[0].D, 10.0 * r, 1e-12 * r);  // sites carry sqrt(3), sqrt(6) roundings
}

TEST(Fragments, RejectsInconsistentInput) {
  Cluster c{{Vec3(0, 0, 0), Vec3(1, 0, 0)}, {0.5, 0.5}, {1.0}, {0}, {1}, {1}};
  EXPECT_THROW(fragments_of(c), std::invalid_argument);  // one mass short
  c.m.push_back(1.0);
  EXPECT_NO_THROW(fragments_of(c));
  c.bj[0] = 2;
  c.intact[0] = 0;
  EXPECT_THROW(fragments_of(c), std::invalid_argument);  // even a broken bond must be valid
  c.intact.push_back(1);
  EXPECT_THROW(fragments_of(c), std::invalid_argument);  // one more state than bonds
}

RC_GTEST_PROP(Fragments, PartitionConnectedComponentsAndSize, ()) {
  const Cluster c = *gen_cluster();
  const Fragments f = fragments_of(c);
  RC_ASSERT(f.label.size() == c.x.size());
  Index total_balls = 0;
  double total_mass = 0.0, fragment_mass = 0.0;
  for (double m : c.m) total_mass += m;
  for (std::size_t k = 0; k < f.list.size(); ++k) {
    if (k > 0) RC_ASSERT(f.list[k - 1].label < f.list[k].label);
    total_balls += f.list[k].balls;
    fragment_mass += f.list[k].mass;
  }
  RC_ASSERT(total_balls == static_cast<Index>(c.x.size()));
  RC_ASSERT(std::abs(fragment_mass - total_mass) <= 1e-12 * total_mass);  // summation order
  // Ends of every intact bond share a fragment ...
  for (std::size_t b = 0; b < c.bi.size(); ++b)
    if (c.intact[b]) RC_ASSERT(f.label[c.bi[b]] == f.label[c.bj[b]]);
  // ... and each fragment is connected by intact bonds: a search from its label reaches all.
  std::vector<std::vector<Index>> adj(c.x.size());
  for (std::size_t b = 0; b < c.bi.size(); ++b)
    if (c.intact[b]) adj[c.bi[b]].push_back(c.bj[b]), adj[c.bj[b]].push_back(c.bi[b]);
  for (const auto& [label, ids] : members_by_label(f)) {
    RC_ASSERT(ids.front() == label);  // the smallest member
    const Fragment& g = fragment_with_label(f, label);
    RC_ASSERT(g.label == label);
    RC_ASSERT(g.balls == static_cast<Index>(ids.size()));
    std::vector<char> seen(c.x.size(), 0);
    std::vector<Index> reached{label};  // breadth-first: the list is its own queue
    seen[label] = 1;
    for (std::size_t q = 0; q < reached.size(); ++q)
      for (Index b : adj[reached[q]]) if (!seen[b]) seen[b] = 1, reached.push_back(b);
    RC_ASSERT(reached.size() == ids.size());
    RC_CLASSIFY(ids.size() > 64, "fragment over 64 balls");
    // Same definition evaluated with Eigen's norm: equal up to its rounding.
    RC_ASSERT(std::abs(g.D - reference_D(c, ids)) <= 1e-14 * g.D);
  }
}

// Random clouds of 65 to 400 balls in boxes of random aspect ratio, chained by intact bonds into
// one fragment: the exact pruning for big fragments must find the brute-force maximum.
RC_GTEST_PROP(Fragments, BigFragmentSizeEqualsBruteForce, ()) {
  const auto k = static_cast<std::size_t>(*rc::gen::inRange(65, 401));
  const Vec3 box(*rc::gen::inRange(1, 100), *rc::gen::inRange(1, 100), *rc::gen::inRange(1, 100));
  const bool equal_radii = *rc::gen::arbitrary<bool>();
  const auto ints = *rc::gen::container<std::vector<int>>(4 * k, rc::gen::inRange(0, 1000));
  Cluster c;
  for (std::size_t a = 0; a < k; ++a) {
    c.x.push_back(1e-5 * box.cwiseProduct(Vec3(ints[4 * a], ints[4 * a + 1], ints[4 * a + 2])));
    c.r.push_back(equal_radii ? 1e-3 : 1e-5 * (1 + ints[4 * a + 3]));
    c.m.push_back(ball_mass(c.r.back()));
    if (a > 0) c.bi.push_back(Index(a - 1)), c.bj.push_back(Index(a)), c.intact.push_back(1);
  }
  std::vector<Index> ids(k);
  for (std::size_t a = 0; a < k; ++a) ids[a] = static_cast<Index>(a);
  const Fragments f = fragments_of(c);
  RC_ASSERT(f.list.size() == 1u);
  RC_ASSERT(std::abs(f.list[0].D - reference_D(c, ids)) <= 1e-14 * f.list[0].D);  // Eigen norm
}

RC_GTEST_PROP(Fragments, RigidMotionKeepsFragmentsAndSizes, ()) {
  Cluster c = *gen_cluster();
  const Fragments before = fragments_of(c);
  const auto q = *rc::gen::container<std::vector<int>>(3, rc::gen::inRange(-999, 1000));
  const int w = *rc::gen::inRange(1, 1000);  // unit quaternions with w > 0: every rotation
  const Eigen::Matrix3d R = Eigen::Quaterniond(w, q[0], q[1], q[2]).normalized().toRotationMatrix();
  const Vec3 t = 1e-4 * Vec3(*rc::gen::inRange(-100, 101), *rc::gen::inRange(-100, 101),
                             *rc::gen::inRange(-100, 101));
  for (Vec3& p : c.x) p = R * p + t;
  const Fragments after = fragments_of(c);
  RC_ASSERT(after.label == before.label);
  RC_ASSERT(after.list.size() == before.list.size());
  for (std::size_t k = 0; k < before.list.size(); ++k) {
    RC_ASSERT(after.list[k].balls == before.list[k].balls);
    RC_ASSERT(after.list[k].mass == before.list[k].mass);  // same masses, same order
    // Coordinates up to 0.16 m rounded to ~1e-16 relative; D >= 0.1 mm: ~1e-12 relative.
    RC_ASSERT(std::abs(after.list[k].D - before.list[k].D) <= 1e-11 * before.list[k].D);
  }
}

RC_GTEST_PROP(Fragments, ReorderingKeepsFragmentsAndSizes, (std::uint64_t seed)) {
  const Cluster c = *gen_cluster();
  const std::size_t n = c.x.size();
  std::vector<Index> p(n), old(n);  // p: new index of old ball i (Fisher-Yates); old: inverse
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<Index>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = n; i > 1; --i) std::swap(p[i - 1], p[rng() % i]);
  for (std::size_t i = 0; i < n; ++i) old[p[i]] = static_cast<Index>(i);
  Cluster q = c;
  for (std::size_t i = 0; i < n; ++i) q.x[p[i]] = c.x[i], q.r[p[i]] = c.r[i], q.m[p[i]] = c.m[i];
  for (std::size_t b = 0; b < c.bi.size(); ++b) {  // also swap the ends of every other bond
    q.bi[b] = p[b % 2 ? c.bj[b] : c.bi[b]];
    q.bj[b] = p[b % 2 ? c.bi[b] : c.bj[b]];
  }
  const Fragments f = fragments_of(c), g = fragments_of(q);
  std::map<std::vector<Index>, Fragment> old_sets;  // members (old numbering) -> fragment
  for (const auto& [label, ids] : members_by_label(f))
    old_sets[ids] = fragment_with_label(f, label);
  RC_ASSERT(g.list.size() == f.list.size());
  for (const auto& [label, ids] : members_by_label(g)) {
    RC_ASSERT(label == ids.front());  // relabelled to the smallest new index
    std::vector<Index> old_ids;
    for (Index a : ids) old_ids.push_back(old[a]);
    std::sort(old_ids.begin(), old_ids.end());
    const auto it = old_sets.find(old_ids);
    RC_ASSERT(it != old_sets.end());
    const Fragment& h = fragment_with_label(g, label);
    RC_ASSERT(h.D == it->second.D);  // the pair spans are symmetric bits, so the maximum is too
    RC_ASSERT(std::abs(h.mass - it->second.mass) <= 1e-12 * h.mass);  // summation order
  }
}

RC_GTEST_PROP(Fragments, RemovingBallsNeverRaisesSize, ()) {
  const Cluster c = *gen_cluster();
  const auto keep = *rc::gen::container<std::vector<bool>>(c.x.size(), rc::gen::arbitrary<bool>());
  Cluster s;
  std::vector<Index> new_index(c.x.size(), -1), old_index;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    if (!keep[i]) continue;
    new_index[i] = static_cast<Index>(s.x.size());
    old_index.push_back(static_cast<Index>(i));
    s.x.push_back(c.x[i]), s.r.push_back(c.r[i]), s.m.push_back(c.m[i]);
  }
  for (std::size_t b = 0; b < c.bi.size(); ++b) {
    if (new_index[c.bi[b]] < 0 || new_index[c.bj[b]] < 0) continue;
    s.bi.push_back(new_index[c.bi[b]]), s.bj.push_back(new_index[c.bj[b]]);
    s.intact.push_back(c.intact[b]);
  }
  const Fragments whole = fragments_of(c), part = fragments_of(s);
  for (const auto& [label, ids] : members_by_label(part)) {
    const Index parent = whole.label[old_index[label]];
    for (Index a : ids) RC_ASSERT(whole.label[old_index[a]] == parent);  // a subset of one
    // Same pair spans, a subset of them: the maximum cannot grow, not even by rounding.
    RC_ASSERT(fragment_with_label(part, label).D <= fragment_with_label(whole, parent).D);
  }
}

RC_GTEST_PROP(Breakage, IndicesAndQuantileIntegrals, ()) {
  const Cluster c = *gen_cluster();
  Cluster broken = c;
  const auto draws = *rc::gen::container<std::vector<int>>(c.bi.size(), rc::gen::inRange(0, 100));
  const int break_pct = *rc::gen::inRange(0, 101);
  for (std::size_t b = 0; b < c.bi.size(); ++b)
    if (draws[b] < break_pct) broken.intact[b] = 0;
  const Fragments f0 = fragments_of(c), f1 = fragments_of(broken);
  const double du = 74e-6;
  // Unchanged state: exactly zero in both forms.
  RC_ASSERT(breakage_index_linear(f0.list, f0.list, du) == 0.0);
  RC_ASSERT(breakage_index_hardin(f0.list, f0.list, du) == 0.0);
  const double B_lin = breakage_index_linear(f0.list, f1.list, du);
  const double B_log = breakage_index_hardin(f0.list, f1.list, du);
  // Every piece is inside its parent, so D can only shrink; -1e-12 allows the rounding of the
  // two mass-weighted sums when no size changed (e.g. a tetrahedron split into two pairs keeps
  // D = 4 r: a split does not always shrink D).
  RC_ASSERT(B_lin >= -1e-12 && B_log >= -1e-12);
  RC_ASSERT(B_lin < 1.0 && B_log < 1.0);  // every D >= 0.1 mm > du
  bool shrunk = false;  // a piece smaller than its parent by far more than rounding
  for (const Fragment& g : f1.list)
    shrunk |= g.D < (1.0 - 1e-9) * fragment_with_label(f0, f0.label[g.label]).D;
  if (shrunk) RC_ASSERT(B_lin > 0.0 && B_log > 0.0);
  // Paper Eq. 2 as integrals over F of the quantile functions d(F), d0(F).
  const Psd psd0 = mass_psd(f0.list), psd1 = mass_psd(f1.list);
  const double num = integrate_quantiles(psd1, psd0, [](double d, double d0) { return d - d0; });
  const double den = integrate_quantiles(psd1, psd0, [du](double, double d0) { return du - d0; });
  RC_ASSERT(std::abs(num / den - B_lin) <= 1e-10);  // sums of <= 2k terms of size ~mean(D0)
  // Hardin's potential is the same kind of integral of max(0, log10(d / du)).
  const auto P0 = [du](double, double d0) { return std::max(0.0, std::log10(d0 / du)); };
  const auto P1 = [du](double d, double) { return std::max(0.0, std::log10(d / du)); };
  const double Bp0 = integrate_quantiles(psd1, psd0, P0), Bp1 = integrate_quantiles(psd1, psd0, P1);
  RC_ASSERT(std::abs((Bp0 - Bp1) / Bp0 - B_log) <= 1e-10);  // as above, terms of size ~1
}

RC_GTEST_PROP(Psd, StepsArePassingFractions, ()) {
  const Fragments f = fragments_of(*gen_cluster());
  const Psd psd = mass_psd(f.list);
  double M = 0.0;
  for (const Fragment& g : f.list) M += g.mass;
  RC_ASSERT(psd.D.size() == psd.passing.size());
  RC_ASSERT(psd.passing.back() == 1.0);
  for (std::size_t k = 0; k < psd.D.size(); ++k) {
    if (k > 0) RC_ASSERT(psd.D[k - 1] < psd.D[k] && psd.passing[k - 1] <= psd.passing[k]);
    double below = 0.0;  // kg with size <= D[k], summed directly
    for (const Fragment& g : f.list) below += g.D <= psd.D[k] ? g.mass : 0.0;
    RC_ASSERT(std::abs(psd.passing[k] - below / M) <= 1e-12);  // summation order
  }
}

TEST(Psd, TiesShareAStepAndRowsRoundTrip) {
  const double u = 0x1p-10;  // m, about 1 mm; sizes and means below are exact in binary
  const std::vector<Fragment> list{{0, 1, 1.0, 3 * u}, {1, 1, 1.0, u}, {2, 1, 1.0, 2 * u},
                                   {3, 1, 1.0, 2 * u}};
  const Psd psd = mass_psd(list);
  EXPECT_EQ(psd.D, (std::vector<double>{u, 2 * u, 3 * u}));
  EXPECT_EQ(psd.passing, (std::vector<double>{0.25, 0.75, 1.0}));
  EXPECT_EQ(mass_mean_size(list), 2 * u);  // (3 + 1 + 2 + 2) u / 4
  std::ostringstream os;
  write_psd_header(os);
  write_psd_rows(os, 0.1, psd);
  std::istringstream is(os.str());
  std::string line;
  std::getline(is, line);
  EXPECT_EQ(line, "D,passing,strain");
  for (std::size_t k = 0; k < psd.D.size(); ++k) {
    ASSERT_TRUE(std::getline(is, line));
    char* end = line.data();
    EXPECT_EQ(std::strtod(end, &end), psd.D[k]);  // %.17g round-trips every double
    EXPECT_EQ(std::strtod(end + 1, &end), psd.passing[k]);
    EXPECT_EQ(std::strtod(end + 1, &end), 0.1);
    EXPECT_EQ(*end, '\0');
  }
  EXPECT_FALSE(std::getline(is, line));
  EXPECT_THROW(breakage_index_linear({{0, 1, 1.0, 50e-6}}, list), std::invalid_argument);
  EXPECT_THROW(breakage_index_hardin({{0, 1, 1.0, 50e-6}}, list), std::invalid_argument);
}

TEST(Breakage, BondBrokenRatio) {
  EXPECT_EQ(bond_broken_ratio(0, 0), 0.0);
  EXPECT_EQ(bond_broken_ratio(3, 12), 0.25);  // exact in binary
  EXPECT_EQ(bond_broken_ratio(12, 12), 1.0);
  EXPECT_THROW(bond_broken_ratio(5, 4), std::invalid_argument);
  EXPECT_THROW(bond_broken_ratio(-1, 4), std::invalid_argument);
}

RC_GTEST_PROP(Breakage, BondBrokenRatioIsNbOverNp, ()) {
  const std::int64_t Np = *rc::gen::inRange<std::int64_t>(1, 1000000000);
  const std::int64_t Nb = *rc::gen::inRange<std::int64_t>(0, Np + 1);
  const double Bb = bond_broken_ratio(Nb, Np);
  RC_ASSERT(Bb >= 0.0 && Bb <= 1.0);
  RC_ASSERT(std::abs(Bb * static_cast<double>(Np) - static_cast<double>(Nb)) <=
            1e-15 * static_cast<double>(Np));  // one rounded division, one product
}
