// The leapfrog update of free balls (physics/leapfrog.hpp) and the moves of consecutive Vec3
// into lanes (lanes/lane2.hpp): the engine integrates two, four or eight balls per instruction, which
// must give the bits of one ball at a time.
#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "lanes/lane8.hpp"
#include "physics/leapfrog.hpp"

using namespace crumble;

namespace {

double draw(double lo, double hi) {
  const auto k = *rc::gen::resize(100, rc::gen::inRange<std::int64_t>(0, std::int64_t{1} << 53));
  return lo + (hi - lo) * (static_cast<double>(k) * 0x1.0p-53);
}
// A component that is sometimes exactly zero (of either sign): damping treats v = 0 apart.
double draw_component(double h) {
  switch (*rc::gen::inRange(0, 8)) {
    case 0: return 0.0;
    case 1: return -0.0;
    default: return draw(-h, h);
  }
}
Vec3 draw_vec(double h) { return {draw_component(h), draw_component(h), draw_component(h)}; }
bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), sizeof(Vec3)) == 0; }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// The inputs of one ball.
struct Ball {
  Vec3 v, w, f_damping_last, m_damping_last, f, t, f_body, m_applied;
  double inv_m, inv_I;
};
Ball draw_ball() {
  return {draw_vec(1.0), draw_vec(100.0), draw_vec(1e-3), draw_vec(1e-7), draw_vec(1e-2),
          draw_vec(1e-6), draw_vec(1e-3), draw_vec(1e-7), draw(1e3, 1e5), draw(1e8, 1e11)};
}

// W balls on lanes against W single updates; every output, bit for bit.
template <class L>
void check_lanes(const std::vector<Ball>& balls, double alpha, double dt, bool rotation) {
  constexpr int W = L::width;
  std::vector<Vec3> v(W), w(W), fb(W), mb(W), f(W), t(W), F(W), M(W);
  for (int k = 0; k < W; ++k) {
    const Ball& b = balls[std::size_t(k)];
    v[k] = b.v; w[k] = b.w; fb[k] = b.f_damping_last; mb[k] = b.m_damping_last;
    f[k] = b.f; t[k] = b.t; F[k] = b.f_body; M[k] = b.m_applied;
  }
  auto in = [](const std::vector<Vec3>& u) { V3<L> out; load_vec3s(u.data(), out); return out; };
  FreeBall<L> lanes{in(v), in(w), in(fb), in(mb), L(0.0), L(0.0), L(0.0), L(0.0), L(0.0), L(0.0)};
  integrate_free(lanes, in(f), in(t), in(F), in(M),
                 gather<L>([&](int k) { return balls[std::size_t(k)].inv_m; }),
                 gather<L>([&](int k) { return balls[std::size_t(k)].inv_I; }), alpha, dt, rotation);
  std::vector<Vec3> v_out(W), w_out(W), fb_out(W), mb_out(W);
  store_vec3s(v_out.data(), lanes.v);
  store_vec3s(w_out.data(), lanes.w);
  store_vec3s(fb_out.data(), lanes.f_damping_last);
  store_vec3s(mb_out.data(), lanes.m_damping_last);
  const Unpacked<L> terms[6] = {Unpacked<L>(lanes.damping_t), Unpacked<L>(lanes.body_t), Unpacked<L>(lanes.kinetic_t),
                             Unpacked<L>(lanes.damping_r), Unpacked<L>(lanes.body_r), Unpacked<L>(lanes.kinetic_r)};
  for (int k = 0; k < W; ++k) {
    const Ball& b = balls[std::size_t(k)];
    FreeBall<double> one{V3<double>(b.v), V3<double>(b.w), V3<double>(b.f_damping_last), V3<double>(b.m_damping_last),
                         0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    integrate_free(one, V3<double>(b.f), V3<double>(b.t), V3<double>(b.f_body), V3<double>(b.m_applied),
                   b.inv_m, b.inv_I, alpha, dt, rotation);
    RC_ASSERT(same_bits(v_out[k], one.v.vec()));
    RC_ASSERT(same_bits(fb_out[k], one.f_damping_last.vec()));
    RC_ASSERT(same_bits(terms[0].lane[k], one.damping_t));
    RC_ASSERT(same_bits(terms[1].lane[k], one.body_t));
    RC_ASSERT(same_bits(terms[2].lane[k], one.kinetic_t));
    if (rotation) {
      RC_ASSERT(same_bits(w_out[k], one.w.vec()));
      RC_ASSERT(same_bits(mb_out[k], one.m_damping_last.vec()));
      RC_ASSERT(same_bits(terms[3].lane[k], one.damping_r));
      RC_ASSERT(same_bits(terms[4].lane[k], one.body_r));
      RC_ASSERT(same_bits(terms[5].lane[k], one.kinetic_r));
    }
  }
}

// The AVX kernel needs an AVX caller that inlines it (lanes/lane4.hpp).
[[CRUMBLE_AVX, gnu::flatten]] void check_four_lanes(const std::vector<Ball>& balls, double alpha,
                                                    double dt, bool rotation) {
  check_lanes<Lane4>(balls, alpha, dt, rotation);
}

[[CRUMBLE_AVX512, gnu::flatten]] void check_eight_lanes(const std::vector<Ball>& balls, double alpha,
                                                        double dt, bool rotation) {
  check_lanes<Lane8>(balls, alpha, dt, rotation);
}

}  // namespace

RC_GTEST_PROP(Leapfrog, TwoLanesAreTwoSingleBalls, ()) {
  const std::vector<Ball> balls{draw_ball(), draw_ball()};
  check_lanes<Lane2>(balls, draw(0.0, 0.99), draw(1e-9, 1e-6), *rc::gen::arbitrary<bool>());
}

RC_GTEST_PROP(Leapfrog, FourLanesAreFourSingleBalls, ()) {
  // The engine runs four lanes exactly on CPUs with AVX (engine.hpp, kernels); every x86-64 CPU
  // since 2011 has it, so a CPU without it fails here rather than skip the check.
  RC_ASSERT(cpu_has_avx());
  const std::vector<Ball> balls{draw_ball(), draw_ball(), draw_ball(), draw_ball()};
  check_four_lanes(balls, draw(0.0, 0.99), draw(1e-9, 1e-6), *rc::gen::arbitrary<bool>());
}

// load_vec3s puts p[k] in lane k and store_vec3s puts it back, for both widths; the distinct
// values catch any lane or component swap.
template <class L>
void check_vec3s() {
  constexpr int W = L::width;
  std::vector<Vec3> p(W + 1), q(W + 1, Vec3(-1.0, -1.0, -1.0));
  for (int k = 0; k < W + 1; ++k) p[k] = Vec3(10.0 * k + 1.0, 10.0 * k + 2.0, 10.0 * k + 3.0);
  V3<L> lanes;
  load_vec3s(p.data(), lanes);
  const Unpacked3<L> s(lanes);
  for (int k = 0; k < W; ++k) EXPECT_TRUE(same_bits(s[k], p[k])) << "lane " << k;
  store_vec3s(q.data(), lanes);
  for (int k = 0; k < W; ++k) EXPECT_TRUE(same_bits(q[k], p[k])) << "ball " << k;
  EXPECT_TRUE(same_bits(q[W], Vec3(-1.0, -1.0, -1.0))) << "wrote past its W balls";
}
[[CRUMBLE_AVX, gnu::flatten]] void check_vec3s_four() { check_vec3s<Lane4>(); }
[[CRUMBLE_AVX512, gnu::flatten]] void check_vec3s_eight() { check_vec3s<Lane8>(); }

TEST(Lanes, Vec3sGoToTheirLanesAndBack) {
  check_vec3s<Lane2>();
  ASSERT_TRUE(cpu_has_avx()) << "the four-lane kernels need AVX";
  check_vec3s_four();
}
TEST(Lanes, EightVec3sGoToTheirLanesAndBack) {
  if (!cpu_has_avx512vl()) GTEST_SKIP() << "no AVX-512VL: the engine never runs eight lanes here";
  check_vec3s_eight();
}

TEST(Leapfrog, EightLanesAreEightSingleBalls) {
  // The engine runs eight lanes only on CPUs with AVX-512F and VL (engine.hpp, kernels).
  if (!cpu_has_avx512vl()) GTEST_SKIP() << "no AVX-512VL: the engine never runs eight lanes here";
  EXPECT_TRUE(rc::check("eight lanes are eight single balls", [] {
    std::vector<Ball> balls;
    for (int k = 0; k < 8; ++k) balls.push_back(draw_ball());
    check_eight_lanes(balls, draw(0.0, 0.99), draw(1e-9, 1e-6), *rc::gen::arbitrary<bool>());
  }));
}
