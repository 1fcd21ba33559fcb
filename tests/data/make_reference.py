"""Reference packings for the bit-identity test (tests/test_reference.py).

Generated once, at commit fc54a13 (the last commit before the model-seam refactor), with
``python tests/data/make_reference.py``; the test recomputes the same quantities with the
current code and asserts equality to the last bit.  Not rerun by the tests.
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
    jam = find_phi_c(random_packing(n, dim, phi0, seed, alpha))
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


if __name__ == "__main__":
    here = Path(__file__).parent
    for case in CASES:
        dim, alpha, n, seed, _ = case
        arrays = case_arrays(*case)
        np.savez_compressed(here / f"reference_{dim}d_a{alpha:g}_N{n}_s{seed}.npz", **arrays)
        print(case, {k: np.asarray(v).shape for k, v in arrays.items()})
