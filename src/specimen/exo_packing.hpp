// Exo-spheres of the paper's specimen (section 2.1; MODEL section 4): diameters drawn from the
// agglomerate PSD, scaled to the target void ratio, placed at random in the box and relaxed by
// radius expansion (frictionless, six fixed walls, deterministic) until at rest.
#pragma once
#include <utility>
#include <vector>

#include "core/vec.hpp"
#include "input/scene_spec.hpp"
#include "specimen/random.hpp"

namespace crumble {

struct ExoPacking {
  std::vector<Vec3> centre;    // m, in the box [0, box]
  std::vector<double> radius;  // m, after scaling
  double scale_factor = 1.0;   // common factor applied to every drawn diameter
  double void_ratio = 0.0;     // achieved V_box / V_solid - 1, V_solid = sum 4/3 pi R^3
  double mean_overlap = 0.0;   // over overlapping pairs, overlap / smaller radius of the pair
  double max_overlap = 0.0;    // largest overlap / smaller radius (0 if none overlap)
  int iterations = 0;          // relaxation sweeps over all spheres, summed over increments
};

// Inverse-transform sampler of diameters from a piecewise-linear passing table (m).
// - by = count: the table is the count CDF; u is mapped through its inverse, linear per segment.
// - by = mass: the table is the mass CDF F_m. Its density is constant per segment, s = dF_m/dD;
//   a sphere's mass goes as D^3, so the count density is f_n(D) ~ s D^-3. Per segment
//   [D_a, D_b] its integral is w = s (D_a^-2 - D_b^-2) / 2, and inside the segment the count
//   CDF inverts in closed form: D^-2 = D_a^-2 - 2 c / s for a count c into the segment.
// One uniform per draw; only + - * / sqrt, so the bits are the same on every CPU.
class DiameterSampler {
 public:
  explicit DiameterSampler(const PsdSpec& psd);  // throws std::invalid_argument on a bad table
  double draw(Rng& rng) const;

 private:
  PsdSpec psd_;
  std::vector<double> cumulative_;  // by = mass: count weight up to the start of each segment
  std::vector<double> slope_;       // by = mass: s = dF_m/dD per segment (1/m)
};

// All pairs i < j with |x_i - x_j| < r_i + r_j + margin (m), sorted by (i, j), found with a
// uniform cell grid (cells at least 2 max(r) + margin wide, so 27 cells cover every candidate).
std::vector<std::pair<Index, Index>> pairs_within(const std::vector<Vec3>& x,
                                                  const std::vector<double>& r, double margin);

// Steps 1-2 of the specimen (MODEL (32)-(35)). The walls are rigid (see exo_packing.cpp): every centre
// ends at least its R from each wall. Consumes from rng, in this order: N uniforms for the
// diameters, then 3 N for the starting centres (sphere by sphere, x, y, z). Throws
// std::invalid_argument if the spec is unusable (N < 1, a box edge or e0 not positive, a
// scaled sphere wider than the box), std::runtime_error if the packing does not come to rest.
ExoPacking pack_exo_spheres(const SpecimenSpec& spec, Rng& rng);

}  // namespace crumble
