// The shear spring of a contact and its Coulomb limit (MODEL (17)-(19)), shared by the linear
// and the Hertz-Mindlin laws: the stored shear force, already carried onto the new plane, takes
// the increment -k_s dUs and is cut back to the sliding limit mu Fn.
//
// Friction dissipation (MODEL (19)): with the slip part dUs_slip = dUs - dUs_elastic and
// dUs_elastic = -(Fs_new - Fs_rot)/k_s, E_f = -1/2 (Fs_rot + Fs_new) . dUs_slip, which closes
// the energy balance exactly for the trapezoidal work of the shear force. It can come out
// negative only in a step whose shear increment exceeds both the old and the new sliding
// limit (a contact a step old reversing); such a step books 0 and its O(dt^2) mismatch stays
// in the energy residual, so friction never adds energy.
#pragma once
#include <cmath>

#include "core/v3.hpp"

namespace crumble {

// Over the number type T (core/v3.hpp): T = double for one contact.
template <class T>
struct CoulombShear {
  V3<T> Fs;         // N, new shear force on j
  T slip;           // J, friction dissipation of this step (>= 0)
  MaskOf<T> slips;  // the trial force exceeded the limit
};

// ks: shear stiffness (N/m); limit: the sliding limit mu Fn (N, >= 0); dUs: shear displacement
// increment of j relative to i in the new plane (m); Fs_rot: the stored shear force on the new
// plane (N).
template <class T>
inline CoulombShear<T> coulomb_shear(T ks, T limit, const V3<T>& dUs, const V3<T>& Fs_rot) {
  using std::sqrt;
  CoulombShear<T> out{Fs_rot - ks * dUs, T(0.0), T(0.0) > T(0.0)};
  const T F2 = dot(out.Fs, out.Fs);
  out.slips = F2 > limit * limit;
  if (any(out.slips)) {  // a lane that does not slip keeps its values (select)
    const V3<T> Fs_new = out.Fs * (limit / sqrt(F2));
    const V3<T> dUs_slip = dUs + (Fs_new - Fs_rot) / ks;
    const T E_f = T(-0.5) * dot(Fs_rot + Fs_new, dUs_slip);
    out.slip = select(out.slips, select(E_f > T(0.0), E_f, T(0.0)), out.slip);
    out.Fs = select(out.slips, Fs_new, out.Fs);
  }
  return out;
}

}  // namespace crumble
