// Particle size distribution and breakage indices (MODEL (43)-(48), paper Eqs. 1-2).
//
// The PSD of a set of fragments is the mass fraction passing F(D): the fraction of the total
// mass in fragments of size <= D (each fragment weighted by its mass, sizes from paper Eq. 3).
// For finitely many fragments F is a right-continuous step function, stored as its steps:
// D[k] strictly ascending (fragments of exactly equal D share one step) and passing[k] the
// value of F on [D[k], D[k+1]); F = 0 below D[0] and passing.back() = 1 exactly.
// The matching quantile function d(F), F in (0, 1], is D[k] for passing[k-1] < F <= passing[k].
#pragma once
#include "breakage/fragments.hpp"

#include <cstdint>
#include <iosfwd>
#include <vector>

namespace crumble {

struct Psd {
  std::vector<double> D;        // m, distinct fragment sizes, strictly ascending
  std::vector<double> passing;  // mass fraction with size <= D[k], non-decreasing, last = 1
};

// Empty input gives an empty Psd. Throws std::invalid_argument if the total mass is not > 0.
Psd mass_psd(const std::vector<Fragment>& fragments);

// m: the mass-weighted mean size sum(m D) / sum(m) = int_0^1 d(F) dF.
// Throws std::invalid_argument if the list is empty or the total mass is not > 0.
double mass_mean_size(const std::vector<Fragment>& fragments);

// Relative breakage index, paper Eq. 2 as printed (sizes on a linear axis):
// B_r = int (d - d0) dF / int (du - d0) dF = (mean_m(D0) - mean_m(D)) / (mean_m(D0) - du),
// du = 74 um (m) the finest size that counts. 0 for an unchanged PSD; it grows as fragments
// shrink and would reach 1 if everything were ground to du.
// Throws std::invalid_argument unless mean_m(D0) > du (the index is undefined otherwise).
double breakage_index_linear(const std::vector<Fragment>& initial,
                             const std::vector<Fragment>& now, double du = 74e-6);

// Hardin (1985) on the log axis: breakage potential Bp = sum_f w_f max(0, log10(D_f / du)),
// w_f the mass fraction of fragment f; B_r = (Bp0 - Bp) / Bp0. log10 comes from libm, which may
// differ by an ulp across CPUs; this is a reported metric and never feeds back into the motion.
// Throws std::invalid_argument unless Bp0 > 0 (some initial fragment larger than du).
double breakage_index_hardin(const std::vector<Fragment>& initial,
                             const std::vector<Fragment>& now, double du = 74e-6);

// Paper Eq. 1: B_b = N_b / N_p, bonds broken during shearing over bonds intact when shearing
// started; 0 when N_p = 0. Throws std::invalid_argument unless 0 <= N_b <= N_p.
double bond_broken_ratio(std::int64_t broken_during_shear, std::int64_t intact_at_shear_start);

// psd.csv: the header line "D,passing,strain", then one row per PSD step,
// "D,passing,strain" in %.17g (every double round-trips exactly), strain the axial strain of
// the snapshot.
void write_psd_header(std::ostream& os);
void write_psd_rows(std::ostream& os, double strain, const Psd& psd);

}  // namespace crumble
