"""Reference packings for the bit-identity test (tests/test_reference.py).

Generated at commit fc54a13 (the last commit before the model-seam refactor) and again on
2026-12-18 (new library builds, the Hernian continuation: tests/test_reference.py), and the
pressure entries of reference_extra.npz on 2026-12-20 (the secant pressure walk of
``jamming._pressure_walk``: the at_pressure packing moved by 1.8e-6 in position, 5e-8 in P), with
``python tests/data/make_reference.py``; the test recomputes the same quantities with the
current code and asserts equality to the last bit.  Not rerun by the tests.  The phi_c
protocol of that commit is named explicitly (``"quench_decompress"``; O'Hern's walk from below
jamming is the default since issue 13).  Run as a script it
pins the phi_c search of that commit (Newton in every minimization, trials stopped at low / 100:
``jamming.SEARCH_NEWTON``, ``jamming.TRIAL_STOP``), so the files it writes are the same.
"""
from pathlib import Path

import numpy as np

from jamrepro.observables.moduli import elastic_moduli, strain_responses
from jamrepro.observables.modes import vibrational_modes
from jamrepro.protocols.jamming import compress_to, find_phi_c, random_packing
from jamrepro.solvers.extended import polish_extended

CASES = [(2, 2.0, 64, 0, 0.86), (2, 2.0, 64, 1, 0.86), (2, 2.5, 64, 0, 0.86), (3, 2.0, 64, 0, 0.66)]
DELTA_PHI = (1e-6, 1e-3, 1e-1)


def case_arrays(dim, alpha, n, seed, phi0):
    jam = find_phi_c(random_packing(n, dim, phi0, seed, alpha), "quench_decompress")
    out = {"phic_position": jam.result.packing.positions, "phi_c": jam.phi_c, "phi_band": jam.phi_band,
           "minimizations": jam.minimizations, "phic_fire_steps": jam.fire_steps}
    for k, dphi in enumerate(DELTA_PHI):
        res = compress_to(jam, dphi)
        out[f"dphi{k}_position"] = res.packing.positions
        out[f"dphi{k}_energy"] = res.energy
        out[f"dphi{k}_residual"] = res.residual
        out[f"dphi{k}_fire_steps"] = res.fire_steps
        out[f"dphi{k}_newton_steps"] = res.newton_steps
        if k == 0 and alpha == 2.0:
            ext = polish_extended(res.packing)
            out["extended_x_hi"], out["extended_x_lo"] = ext.x_hi, ext.x_lo
        if k == 1:
            resp = strain_responses(res.packing)
            mod = elastic_moduli(res.packing, responses=resp)
            for key in ("P", "K", "K_affine", "G", "G_affine"):
                out[f"moduli_{key}"] = mod[key]
            out["shear_xy_u"] = resp["shear_xy"].u
            out["omega"] = vibrational_modes(res.packing).omega
    return out


def extra_arrays():
    """Paths the cases above do not take: the pressure protocol, a sheared box, the Hernian law,
    and ensembles made, compressed and merged through io (only API that existed at fc54a13)."""
    import tempfile

    from jamrepro import Box, Packing, minimize
    from jamrepro.io.ensemble import compress_ensemble, make_ensemble, merge_chunks, write_ensemble
    from jamrepro.io.netcdf import open_dataset
    from jamrepro.protocols.jamming import at_pressure
    out = {}
    jam = find_phi_c(random_packing(64, 2, 0.86, 0), "quench_decompress")
    res = at_pressure(jam, 1e-3)
    out["pressure_position"], out["pressure_value"] = res.packing.positions, res.pressure
    p = random_packing(64, 2, 0.9, 7)
    res = minimize(Packing(p.positions, p.radii, Box(p.box.lengths, 0.2)))
    out["sheared_position"], out["sheared_stress"] = res.packing.positions, res.stress
    h = compress_to(jam, 1e-2).packing
    res = minimize(Packing(h.positions, h.radii, h.box, alpha=1.5), raise_on_fail=False)
    out["hernian_position"], out["hernian_residual"] = res.packing.positions, res.residual
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for seeds in ([0, 1], [2]):
            paths.append(f"{tmp}/c{seeds[0]}.nc")
            write_ensemble(compress_ensemble(make_ensemble(16, 2, seeds, "phi_c", phi_c_protocol="quench_decompress"), [1e-3, 1e-1]), paths[-1])
        merged = open_dataset(merge_chunks(paths, f"{tmp}/m.nc"))
        for key in ("position", "pressure", "z", "phi_c", "energy"):
            out[f"ensemble_{key}"] = merged[key].values
    fixed = make_ensemble(16, 3, [3], "fixed_phi")
    out["fixed_phi_position"] = fixed.position.values
    return out


if __name__ == "__main__":
    import jamrepro.protocols.jamming as jamming
    jamming.SEARCH_NEWTON, jamming.TRIAL_STOP = True, 1e-2
    here = Path(__file__).parent
    for case in CASES:
        dim, alpha, n, seed, _ = case
        arrays = case_arrays(*case)
        np.savez_compressed(here / f"reference_{dim}d_a{alpha:g}_N{n}_s{seed}.npz", **arrays)
        print(case, {k: np.asarray(v).shape for k, v in arrays.items()})
    np.savez_compressed(here / "reference_extra.npz", **extra_arrays())
