// The paper's specimen (section 2.1; MODEL section 4): exo-spheres packed in the box, each replaced by a
// randomly rotated HCP agglomerate with a fraction of its balls removed, touching balls bonded.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec.hpp"
#include "input/scene_spec.hpp"
#include "specimen/exo_packing.hpp"
#include "specimen/random.hpp"

namespace crumble {

struct Specimen {
  std::vector<Vec3> x;             // m, ball centres
  std::vector<double> r;           // m, ball radii (R / 5 of the ball's agglomerate)
  std::vector<Index> agglomerate;  // per ball: index of its exo-sphere / agglomerate
  std::vector<std::pair<Index, Index>> bonds;  // i < j, sorted by (i, j)
  ExoPacking exo;                  // the packing the agglomerates replaced
  double max_ball_overlap = 0.0;      // m, largest r_i + r_j - |x_j - x_i| over balls of
                                      // different agglomerates (0 if none overlap)
  double max_ball_overlap_rel = 0.0;  // largest such overlap / the smaller r of the pair
};

// Appends one agglomerate (MODEL (36)) to s: the template of ball radius R / 5 turned by a
// rotation drawn from rng (random_rotation), centred on `centre` (m), then `removed` of its balls
// drawn for removal (partial Fisher-Yates, `removed` draws of below()); the remaining balls
// in template order with agglomerate index `id`, and the template's touching pairs of
// remaining balls as bonds.
void add_agglomerate(Specimen& s, const Vec3& centre, double R, int removed, Index id, Rng& rng);

// Builds the specimen (MODEL (36)) from one generator seeded with seed. Draw order:
//   1. pack_exo_spheres: N diameters, then 3 N starting coordinates;
//   2. agglomerate by agglomerate, in exo-sphere order: its rotation (random_rotation), then
//      the removed balls (partial Fisher-Yates: round(removed_fraction * 57) draws of below()).
// Ball indices: agglomerate by agglomerate, balls in template order, removed ones skipped.
// Bonds: the template's touching pairs whose two balls remain (centre distance 2 r, relative
// tolerance 1e-6, which rotation and translation keep to rounding).
// Every ball lies wholly inside the box: its centre is within R - r of its exo-sphere's centre,
// which the packing keeps at least R from every wall.
Specimen build_specimen(const SpecimenSpec& spec, std::uint64_t seed);

}  // namespace crumble
