// Timing of find_fragments on a paper-sized specimen (MODEL sections 4 and 6): 562 agglomerates,
// each the 57-ball HCP template minus 6 random balls (no rotation, they do not affect the
// graph), on a cubic grid, about 28,700 balls and 102,000 bonds; 5% of the bonds broken at
// random. Prints the counts and the median wall time of 21 calls. Usage: bench_fragments [seed]
#include "breakage/fragments.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <vector>

using crumble::Index;
using crumble::Vec3;

namespace {

// Uniform in [0, 1) from the top 53 bits of one 64-bit word (no std distributions).
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// The template of MODEL (30): HCP sites r (2i + ((j+k) mod 2), sqrt(3) (j + (k mod 2)/3), (2 sqrt(6)/3) k)
// with |x| <= R - r = 4 r (relative tolerance 1e-9).
std::vector<Vec3> hcp_template(double r) {
  std::vector<Vec3> sites;
  const double limit = 4.0 * r * (1.0 + 1e-9);
  for (int k = -5; k <= 5; ++k) {
    for (int j = -5; j <= 5; ++j) {
      for (int i = -5; i <= 5; ++i) {
        const int jk = ((j + k) % 2 + 2) % 2;
        const int km = (k % 2 + 2) % 2;
        const Vec3 s = r * Vec3(2.0 * i + jk, std::sqrt(3.0) * (j + km / 3.0),
                                (2.0 * std::sqrt(6.0) / 3.0) * k);
        if (s.norm() <= limit) sites.push_back(s);
      }
    }
  }
  return sites;
}

}  // namespace

int main(int argc, char** argv) {
  const std::uint64_t seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  std::mt19937_64 rng(seed);
  const double r = 0.4e-3;          // m, ball radius (agglomerate radius 2 mm)
  const double spacing = 12.0 * r;  // m, grid pitch: agglomerates 2 r apart
  const int agglomerates = 562;
  const int removed = 6;            // round(0.10 x 57)
  const std::vector<Vec3> tmpl = hcp_template(r);

  std::vector<Vec3> x;
  std::vector<double> radius, mass;
  std::vector<Index> bond_i, bond_j;
  for (int a = 0; a < agglomerates; ++a) {
    const Vec3 centre = spacing * Vec3(a % 9, (a / 9) % 9, a / 81);
    std::vector<Vec3> sites = tmpl;
    for (int q = 0; q < removed; ++q) {  // remove one uniformly random remaining site
      const auto pick = static_cast<std::size_t>(uniform01(rng) * sites.size());
      sites.erase(sites.begin() + static_cast<std::ptrdiff_t>(pick));
    }
    const auto first = static_cast<Index>(x.size());
    for (const Vec3& s : sites) {
      x.push_back(centre + s);
      radius.push_back(r);
      mass.push_back(2600.0 * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    }
    for (std::size_t p = 0; p < sites.size(); ++p) {
      for (std::size_t q = p + 1; q < sites.size(); ++q) {
        if (std::abs((sites[p] - sites[q]).norm() - 2.0 * r) <= 1e-6 * 2.0 * r) {
          bond_i.push_back(first + static_cast<Index>(p));
          bond_j.push_back(first + static_cast<Index>(q));
        }
      }
    }
  }
  std::vector<std::uint8_t> intact(bond_i.size());
  for (std::uint8_t& s : intact) s = uniform01(rng) < 0.05 ? 0 : 1;

  std::vector<double> ms;
  std::size_t fragments = 0;
  for (int call = 0; call < 21; ++call) {
    const auto t0 = std::chrono::steady_clock::now();
    const crumble::Fragments f = crumble::find_fragments(x, radius, mass, bond_i, bond_j, intact);
    const auto t1 = std::chrono::steady_clock::now();
    fragments = f.list.size();
    ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  std::printf("template balls %zu, balls %zu, bonds %zu, broken %zu, fragments %zu\n",
              tmpl.size(), x.size(), bond_i.size(),
              static_cast<std::size_t>(std::count(intact.begin(), intact.end(), 0)), fragments);
  std::printf("find_fragments: median %.3f ms, min %.3f ms, max %.3f ms over 21 calls\n",
              ms[10], ms.front(), ms.back());
  return 0;
}
