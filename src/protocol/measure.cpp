#include "protocol/measure.hpp"

#include <algorithm>
#include <limits>

#include "breakage/psd.hpp"
#include "engine/scene_build.hpp"

namespace crumble {

BoxStress box_stress(const Scene& s, double back_dt) {
  BoxStress b;
  if (!has_box(s)) return b;
  for (int axis = 0; axis < 3; ++axis) {
    const Wall& lo = s.walls[std::size_t(2 * axis)];
    const Wall& hi = s.walls[std::size_t(2 * axis + 1)];
    b.L[axis] = (hi.point[axis] - back_dt * hi.velocity_prev[axis]) -
                (lo.point[axis] - back_dt * lo.velocity_prev[axis]);
  }
  for (int k = 0; k < 6; ++k) {
    const int axis = k / 2;
    const double area = b.L[(axis + 1) % 3] * b.L[(axis + 2) % 3];
    const Wall& W = s.walls[std::size_t(k)];
    // The wall pushes the balls along its inward normal: compression positive.
    b.sigma_wall[k] = area > 0.0 ? W.force.dot(W.normal) / area : 0.0;
  }
  for (int axis = 0; axis < 3; ++axis)
    b.sigma[axis] = 0.5 * (b.sigma_wall[2 * axis] + b.sigma_wall[2 * axis + 1]);
  return b;
}

std::int64_t count_intact(const Scene& s) {
  std::int64_t n = 0;
  for (const Bond& b : s.bonds) n += b.state.intact ? 1 : 0;
  return n;
}

std::int64_t count_overstressed(const Scene& s) {
  std::int64_t n = 0;
  for (const Bond& b : s.bonds) {
    const BondParams& q = s.bond_params[std::size_t(b.material)];
    n += b.state.intact && (bond_sigma_max(b.state) >= q.sigma_c || bond_tau_max(b.state) >= q.tau_c);
  }
  return n;
}

Fragments scene_fragments(const Scene& s) {
  std::vector<Index> bi(s.bonds.size()), bj(s.bonds.size());
  std::vector<std::uint8_t> intact(s.bonds.size());
  for (std::size_t b = 0; b < s.bonds.size(); ++b) {
    bi[b] = s.bonds[b].i;
    bj[b] = s.bonds[b].j;
    intact[b] = s.bonds[b].state.intact ? 1 : 0;
  }
  return find_fragments(s.x, s.r, s.mass, bi, bj, intact);
}

Row measure(Simulation& sim, const std::string& stage, const StageReference& ref,
            const Fragments& now, double du) {
  if (sim.ledger.on) refresh_stored_energy(sim);
  const Scene& s = sim.scene;
  Row row;
  row.step = s.step - 1;
  row.time = s.time - s.dt;
  row.stage = stage;
  const BoxStress b = box_stress(s, s.dt);
  if (ref.L0.prod() > 0.0) {
    // MODEL (39), (40): compression positive; z is the axial direction.
    row.axial_strain = (ref.L0.z() - b.L.z()) / ref.L0.z();
    row.volumetric_strain = (ref.L0.prod() - b.L.prod()) / ref.L0.prod();
    row.sigma_1 = b.sigma.z();
    row.sigma_3 = 0.5 * (b.sigma.x() + b.sigma.y());
    row.q = row.sigma_1 - row.sigma_3;
    row.p = (row.sigma_1 + 2.0 * row.sigma_3) / 3.0;
    row.stress_ratio = row.p != 0.0 ? row.q / row.p : 0.0;
  }
  row.bonds_intact = count_intact(s);
  constexpr double none = std::numeric_limits<double>::quiet_NaN();
  row.bond_broken_ratio = ref.bonds_intact0 > 0
                              ? bond_broken_ratio(ref.bonds_intact0 - row.bonds_intact, ref.bonds_intact0)
                              : none;
  // B_r needs agglomerates that can break and an initial PSD coarser than d_u (its two forms
  // divide by mean(D0) - d_u and by Hardin's initial breakage potential).
  const bool breakable = !s.bonds.empty() && !ref.fragments0.empty();
  row.breakage_index = breakable && mass_mean_size(ref.fragments0) > du
                           ? breakage_index_linear(ref.fragments0, now.list, du) : none;
  const bool coarser = breakable && std::any_of(ref.fragments0.begin(), ref.fragments0.end(),
                                                [du](const Fragment& f) { return f.D > du; });
  row.breakage_index_hardin = coarser ? breakage_index_hardin(ref.fragments0, now.list, du) : none;
  row.fragments = std::int64_t(now.list.size());
  row.E = sim.ledger;
  return row;
}

}  // namespace crumble
