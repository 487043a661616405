#!/usr/bin/python3
"""Writes two small synthetic crumble run folders for tests/viz/test_figures.sh.

    make_runs.py OUT_DIR   ->  OUT_DIR/run_a, OUT_DIR/run_b

Each holds history.csv (the columns crumble writes: 4 isotropic rows, then 21 shear rows at
axial strain 0..10 %), psd.csv (snapshots at 0, 5 and 10 % strain) and summary.json. The
curves are closed-form shapes with the paper's trends (q, B_b and crushing grow with mu), not
simulation output. run_a's summary.json records the shear friction (0.2), run_b's does not,
so the label falls back to the folder name. The isotropic rows carry a large E_boundary and q
so a figure that forgot to keep only the shear rows would show it.
"""
import json
import math
import os
import sys

HEADER = ("step,time,stage,axial_strain,volumetric_strain,sigma_1,sigma_3,q,p,stress_ratio,"
          "bonds_intact,bond_broken_ratio,breakage_index,breakage_index_hardin,fragments,"
          "E_boundary,E_body,dE_strain,dE_bond,E_friction,dE_kinetic,E_damping,E_bond_released,"
          "E_contact_released,energy_residual,E_d_paper,E_viscous")
SIGMA_3 = 400e3     # Pa, confining stress
VOLUME = 1.9e-6     # m^3, a 12.4 mm cube (scenes/small_triaxial.toml)
N_P = 2000          # bonds intact at the start of shearing


def shear_rows(q_peak, softening, bb_max, dilation):
    """Shear-stage rows: q rises to q_peak (Pa) within ~2 % strain, then softens by the
    fraction `softening`; B_b saturates at bb_max; eps_v contracts then dilates."""
    rows, e_boundary, prev = [], 0.0, None
    for k in range(21):
        eps = 0.005 * k
        q = q_peak * (1.0 - math.exp(-eps / 0.006)) * (1.0 - softening * eps / 0.1)
        s1 = SIGMA_3 + q
        p = SIGMA_3 + q / 3.0
        eps_v = 0.5 * eps * math.exp(-eps / 0.01) - dilation * eps
        if prev is not None:  # boundary work: trapezoid of sigma_1 V d(eps_a) (lateral work
            e_boundary += 0.5 * (s1 + prev[0]) * VOLUME * (eps - prev[1])  # is left out here)
        prev = (s1, eps)
        bb = bb_max * (1.0 - math.exp(-eps / 0.03))
        e_strain = 0.03 * q * VOLUME * (1.0 - math.exp(-eps / 0.01)) / 10.0
        e_bond = 0.2 * e_strain
        e_friction = 0.55 * e_boundary
        e_kinetic = 1e-4 * e_boundary
        e_damping = 0.42 * e_boundary
        e_bond_rel, e_contact_rel = 0.05 * bb * e_boundary, 0.01 * e_boundary
        residual = e_boundary - (e_strain + e_bond + e_friction + e_kinetic + e_damping
                                 + e_bond_rel + e_contact_rel)
        rows.append(dict(stage="shear", axial_strain=eps, volumetric_strain=eps_v, sigma_1=s1,
                         sigma_3=SIGMA_3, q=q, p=p, stress_ratio=q / p,
                         bonds_intact=round(N_P * (1 - bb)), bond_broken_ratio=bb,
                         breakage_index=0.8 * bb, breakage_index_hardin=0.6 * bb,
                         fragments=40 + round(N_P * bb / 10), E_boundary=e_boundary, E_body=0.0,
                         dE_strain=e_strain, dE_bond=e_bond, E_friction=e_friction,
                         dE_kinetic=e_kinetic, E_damping=e_damping, E_bond_released=e_bond_rel,
                         E_contact_released=e_contact_rel, energy_residual=residual,
                         E_d_paper=e_damping + e_bond_rel + e_contact_rel + residual, E_viscous=0.0))
    return rows


def isotropic_rows():
    """Preparation rows: q = 1 MPa and E_boundary = 5 J, far outside the shear ranges."""
    return [dict(stage="isotropic", axial_strain=0.001 * k, volumetric_strain=0.002 * k,
                 sigma_1=SIGMA_3 + 1e6, sigma_3=SIGMA_3, q=1e6, p=SIGMA_3 + 1e6 / 3,
                 stress_ratio=1e6 / (SIGMA_3 + 1e6 / 3), bonds_intact=N_P, bond_broken_ratio=0.9,
                 breakage_index=0.9, breakage_index_hardin=0.9, fragments=40, E_boundary=5.0)
            for k in range(4)]


def psd_rows(fines_at_10pct):
    """(strain, D [m], passing) rows: six equal-mass agglomerate sizes 2.8..5 mm at 0 %; fine
    fragments (0.6..1.5 mm) take a mass fraction growing linearly to fines_at_10pct."""
    coarse = [2.8e-3, 3.2e-3, 3.6e-3, 4.0e-3, 4.4e-3, 5.0e-3]
    fine = [0.6e-3, 1.0e-3, 1.5e-3]
    rows = []
    for strain in (0.0, 0.05, 0.10):
        f = fines_at_10pct * strain / 0.10
        masses = [(d, f / len(fine)) for d in fine] if f > 0 else []
        masses += [(d, (1.0 - f) / len(coarse)) for d in coarse]
        passing = 0.0
        for d, m in masses:
            passing += m
            rows.append((strain, d, min(passing, 1.0)))
    return rows


def write_run(folder, rows, psd, summary):
    os.makedirs(folder, exist_ok=True)
    names = HEADER.split(",")
    with open(os.path.join(folder, "history.csv"), "w") as f:
        f.write(HEADER + "\n")
        for step, row in enumerate(rows):
            full = dict.fromkeys(names, 0.0) | {"step": 500 * step, "time": 1e-5 * step} | row
            f.write(",".join(repr(full[n]) if isinstance(full[n], float) else str(full[n])
                             for n in names) + "\n")
    with open(os.path.join(folder, "psd.csv"), "w") as f:
        f.write("strain,D,passing\n")
        f.writelines(f"{s!r},{d!r},{p!r}\n" for s, d, p in psd)
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)


def main(out):
    stages = [{"name": "isotropic"}, {"name": "shear", "bonds_intact_at_start": N_P}]
    a_stages = [stages[0], dict(stages[1], friction=0.2)]
    write_run(os.path.join(out, "run_a"), isotropic_rows() + shear_rows(500e3, 0.0, 0.04, 0.05),
              psd_rows(0.05), {"scene": "synthetic", "status": "completed", "stages": a_stages})
    write_run(os.path.join(out, "run_b"), isotropic_rows() + shear_rows(800e3, 0.3, 0.09, 0.12),
              psd_rows(0.12), {"scene": "synthetic", "status": "completed", "stages": stages})


if __name__ == "__main__":
    main(sys.argv[1])
