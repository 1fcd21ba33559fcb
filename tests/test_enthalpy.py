"""Enthalpy minimization in a deformable cell (issue 14): the gradient and the cell rows of the
Hessian against finite differences, shear-stabilized packings stress-free to tolerance and stable
to every shear, and the elastic tensor against finite strain re-minimized at fixed cell shape."""
from dataclasses import replace

import numpy as np
import pytest

from jamrepro.model.box import Box
from jamrepro.model.packing import Packing
from jamrepro.model.spheres import SPHERES
from jamrepro.observables.contacts import contact_network
from jamrepro.observables.moduli import elastic_moduli, elastic_tensor, voigt_strains
from jamrepro.observables.stress import stress_tensor
from jamrepro.protocols.jamming import random_packing
from jamrepro.solvers.enthalpy import cell_hessian, cell_strain_entries, enthalpy_kernel, minimize_enthalpy
from jamrepro.solvers.minimize import minimize
from jamrepro.geometry.neighbors import pair_list
from jamrepro.solvers.newton import force_state


def _triclinic(dim, alpha, seed=2, phi=None):
    """A compressed random packing in a tilted cell (every tilt nonzero in 3D)."""
    p = random_packing(48, dim, phi or (0.9 if dim == 2 else 0.7), seed, alpha=alpha)
    tilts = (0.11,) if dim == 2 else (0.11, -0.07, 0.05)
    return minimize(replace(p, box=Box(p.box.lengths, *tilts)), tol=1e-6).packing


def _enthalpy_args(p, P0):
    d = p.dim
    rows, cols = cell_strain_entries(d)
    pi, pj = pair_list(p.positions, p.box.lengths, p.box.tilt, 2 * p.radii.max() + 0.3)
    lbar = p.box.volume ** (1.0 / d)
    nq = p.n * d
    eargs = (SPHERES.kernel_args(p, pi, pj), np.array(p.box.cell), P0, lbar, rows, cols, nq,
             np.empty(nq), np.empty(nq), np.empty((d, d)))
    return enthalpy_kernel(SPHERES.cell_kernel), eargs, np.concatenate([p.positions.ravel(), np.zeros(rows.size)])


@pytest.mark.parametrize("dim,alpha", [(2, 2.0), (2, 2.5), (3, 2.0), (3, 1.5)])
def test_enthalpy_gradient_matches_finite_differences(dim, alpha):
    """-dH/dq of the FIRE kernel, particle and cell coordinates, at a strained cell (e != 0)."""
    p = _triclinic(dim, alpha)
    kernel, eargs, q = _enthalpy_args(p, 3e-3)
    nq = p.n * dim
    rng = np.random.default_rng(1)
    q[nq:] = 1e-3 * rng.normal(size=q.size - nq)          # away from e = 0: the (I + e)^-T factor counts
    f = np.empty_like(q)
    H = kernel(q, eargs, f)
    # a difference of H carries its rounding, ~eps |H| per evaluation, divided by the step
    noise = 50 * np.finfo(float).eps * abs(H) / 1e-6

    def central(k, h):
        qp, qm = q.copy(), q.copy()
        qp[k] += h
        qm[k] -= h
        return -(kernel(qp, eargs, np.empty_like(q)) - kernel(qm, eargs, np.empty_like(q))) / (2 * h)

    check = np.concatenate([rng.choice(nq, 12, replace=False), np.arange(nq, q.size)])
    for k in check:
        # Richardson: the h^2 error of a central difference is large for alpha = 3/2, whose third
        # derivative diverges at small overlaps; (4 D(h/2) - D(h)) / 3 leaves O(h^4)
        fd = (4 * central(k, 1e-6) - central(k, 2e-6)) / 3
        assert f[k] == pytest.approx(fd, rel=1e-6, abs=noise), k


@pytest.mark.parametrize("dim,alpha", [(2, 2.0), (3, 2.5)])
def test_cell_rows_of_the_hessian_match_finite_differences(dim, alpha):
    """Xi_k = d F / d e_k under the affine map and A_kl = d^2 H / de_k de_l (u = 0)."""
    p = _triclinic(dim, alpha)
    P0 = 3e-3
    rows, cols = cell_strain_entries(dim)
    fs = force_state(SPHERES, p, p.positions.ravel().copy(),
                     *pair_list(p.positions, p.box.lengths, p.box.tilt, 2 * p.radii.max() + 0.3))
    xi, A = cell_hessian(SPHERES, p, fs.contacts, P0, rows, cols)
    kernel, eargs, q = _enthalpy_args(p, P0)
    nq = p.n * dim
    lbar = eargs[3]
    h = 1e-7
    for l in range(rows.size):
        fp, fm = np.empty_like(q), np.empty_like(q)
        qp, qm = q.copy(), q.copy()
        qp[nq + l] += h * lbar                                # e_l = +-h
        qm[nq + l] -= h * lbar
        kernel(qp, eargs, fp)
        kernel(qm, eargs, fm)
        # particle forces in the strained frame: f_ref = M^T F, and M = I + O(h): F to O(h) suffices
        # for xi since the contact forces f_ref - F = O(h F) and F = O(residual) is ~0 here
        dF = (fp[:nq] - fm[:nq]) / (2 * h)
        assert np.allclose(dF, xi[l], rtol=1e-5, atol=1e-6 * np.abs(xi).max())
        dg = -(fp[nq:] - fm[nq:]) * lbar / (2 * h)            # d(dH/de_k)/de_l
        assert np.allclose(dg, A[:, l], rtol=1e-5, atol=1e-7 * np.abs(A).max())


@pytest.fixture(scope="module")
def relaxed():
    """Shear-stabilized packings: 2D and 3D, harmonic and Hertzian, low and high pressure."""
    out = {}
    for dim, alpha, P0 in ((2, 2.0, 1e-2), (2, 2.0, 1e-5), (2, 2.5, 1e-4), (3, 2.0, 1e-3), (3, 2.5, 1e-5)):
        p = random_packing(64, dim, 0.86 if dim == 2 else 0.66, seed=5, alpha=alpha)
        out[dim, alpha, P0] = minimize_enthalpy(minimize(p, tol=1e-6).packing, P0)
    return out


def test_shear_stabilized_packings_are_at_their_pressure_and_stable_to_every_shear(relaxed):
    """Judged afresh, not from the minimizer's own record: the stress from a new contact network,
    the force residual from a new pair list, and the shear moduli from the elastic tensor."""
    for (dim, alpha, P0), res in relaxed.items():
        assert res.converged and res.jammed
        p = res.packing
        assert not p.box.is_orthorhombic                          # the cell did shear
        floor_tol = max(1e-10, 10 * res.floor)
        assert np.abs(stress_tensor(p) - P0 * np.eye(dim)).max() <= floor_tol * P0
        net = contact_network(p)
        pi, pj = pair_list(p.positions, p.box.lengths, p.box.tilt, 2 * p.radii.max() + 0.3)
        fs = force_state(SPHERES, p, p.positions.ravel().copy(), pi, pj)
        f = np.linalg.norm(fs.f.reshape(p.n, dim), axis=1)[~net.is_rattler]
        fbar = float(np.mean(SPHERES.contact_force(p, fs.contacts)))
        assert f.max() / fbar <= max(1e-12, 10 * res.floor)
        T = elastic_tensor(p, net)
        # every shear direction, simple and pure: the lowest eigenvalue of the shear block of B is
        # positive (stable), and so is B on every strain (K > 0 too)
        assert T.shear_minimum() > 0, (dim, alpha, P0, T.shear_minimum())
        assert np.linalg.eigvalsh(0.5 * (T.relaxed + T.relaxed.T))[0] > 0
        # a packing rigid to every deformation of its cell needs d(d+1)/2 - 1 contacts more than
        # one in a fixed cell: N_c >= d(N' - 1) + d(d+1)/2
        n_prime = p.n - net.n_rattlers
        assert net.n_backbone_contacts >= dim * (n_prime - 1) + dim * (dim + 1) // 2
        em = elastic_moduli(p, net)
        simple = [i for i, n in enumerate(T.names) if n[0] != n[1]]
        assert np.mean(np.diag(T.relaxed)[simple]) == pytest.approx(em["G"], rel=1e-9)
        assert T.bulk() == pytest.approx(em["K"], rel=1e-9)


def test_newton_with_the_cell_rows_converges_quadratically(relaxed):
    """From a relaxed packing perturbed in its positions and its cell by 1e-7, Newton with the cell
    rows (FIRE told to stop at once) reaches the targets in a few steps; a wrong sign or Schur
    complement would leave it to FIRE."""
    rng = np.random.default_rng(4)
    for key in ((2, 2.0, 1e-2), (3, 2.5, 1e-5)):
        res = relaxed[key]
        p = res.packing
        M = np.eye(p.dim) + 1e-7 * np.triu(rng.normal(size=(p.dim, p.dim)))
        x = (p.positions + 1e-7 * rng.normal(size=p.positions.shape)) @ M.T
        start = replace(p, positions=x, box=Box.from_cell(M @ p.box.cell))
        out = minimize_enthalpy(start, key[2], newton_switch=10.0)
        assert out.converged and out.fire_steps == 0 and 1 <= out.newton_steps <= 6, (key, out.fire_steps, out.newton_steps)


@pytest.fixture(scope="module")
def prestressed():
    """A packing minimized in a fixed square cell: its stress is anisotropic (sigma_xy != 0)."""
    p = minimize(random_packing(64, 2, 0.87, seed=5), tol=1e-13).packing
    s = stress_tensor(p)
    assert abs(s[0, 1]) > 1e-3 * s[0, 0] and abs(s[0, 0] - s[1, 1]) > 1e-3 * s[0, 0]
    return p


def test_elastic_tensor_matches_finite_strain_at_fixed_cell_shape(relaxed, prestressed):
    """B_kl = -d(sigma : e_k)/ds_l by re-minimizing in the strained cell (rotated back to upper
    triangular by QR, which tests the general cell too); central differences at s = 1e-7.  The
    fixed-cell packing's anisotropic stress tests the pre-stress terms beyond an isotropic P."""
    for key in ((2, 2.0, 1e-2), (3, 2.5, 1e-5), "fixed"):
        p = prestressed if key == "fixed" else relaxed[key].packing
        dim = p.dim
        T = elastic_tensor(p)
        basis = voigt_strains(dim)
        s = 1e-7
        for l, e in enumerate(basis.values()):
            sig = []
            for sg in (s, -s):
                M = np.eye(dim) + sg * e
                Q, R = np.linalg.qr(M @ p.box.cell)
                sign = np.sign(np.diag(R))
                Q, R = Q * sign, sign[:, None] * R
                r = minimize(replace(p, positions=p.positions @ M.T @ Q, box=Box.from_cell(R)), tol=1e-13)
                sig.append(Q @ r.stress @ Q.T)
            dsig = (sig[0] - sig[1]) / (2 * s)
            fd = np.array([-np.sum(dsig * ek) for ek in basis.values()])
            assert np.allclose(fd, T.relaxed[:, l], rtol=1e-4, atol=1e-5 * T.bulk()), (key, l, fd, T.relaxed[:, l])


def test_a_stationary_point_unstable_to_shear_is_left_for_a_stable_minimum():
    """A square lattice of equal discs under pressure is force-balanced and isotropically stressed
    by symmetry, an exact stationary point of H, but unstable to shear along the lattice axes'
    diagonals (its nearest-neighbour bonds stretch only at second order while the pre-stress acts).
    The minimizer must not stop there: it kicks off along the unstable cell strain and ends at a
    minimum stable to every shear."""
    a, n = 0.96, 8
    x = np.array([(i * a, j * a) for i in range(n) for j in range(n)]) + 0.01
    p = Packing(x, np.full(n * n, 0.5), Box(np.array([n * a, n * a])))
    P0 = float(np.trace(stress_tensor(p))) / 2
    assert np.abs(stress_tensor(p) - P0 * np.eye(2)).max() < 1e-12 * P0
    assert elastic_tensor(p).shear_minimum() < 0                  # the saddle: G < 0 along some shear
    res = minimize_enthalpy(p, P0)
    assert res.converged and res.kicks >= 1
    assert elastic_tensor(res.packing).shear_minimum() > 0
    saddle = minimize(p, tol=1e-13).energy + P0 * p.box.volume         # H at the square lattice
    assert res.enthalpy < saddle - 1e-6 * abs(saddle)                   # downhill from the saddle


def test_enthalpy_minimization_is_deterministic_and_checks_its_input():
    p = minimize(random_packing(32, 2, 0.86, 9), tol=1e-6).packing
    a, b = minimize_enthalpy(p, 1e-3), minimize_enthalpy(p, 1e-3)
    assert np.array_equal(a.packing.positions, b.packing.positions)
    assert np.array_equal(a.packing.box.cell, b.packing.box.cell)
    for bad in (0.0, -1e-3, np.nan):
        with pytest.raises(ValueError, match="pressure"):
            minimize_enthalpy(p, bad)
    with pytest.raises(ValueError, match="stress_tol"):
        minimize_enthalpy(p, 1e-3, stress_tol=0.0)
    with pytest.raises(ValueError, match="cell_kernel"):
        minimize_enthalpy(p, 1e-3, model=replace(SPHERES, cell_kernel=None))


def test_a_relaxed_ensemble_stores_its_cell_and_reads_it_back_exactly():
    from jamrepro.io.ensemble import make_ensemble, packing_from_dataset, packings_by_pressure, relax_ensemble
    from jamrepro.observables.stress import stress_tensor
    ds = relax_ensemble(make_ensemble(24, 2, [0, 1], "phi_c"), [1e-4, 1e-2])
    assert ds.attrs["protocol"] == "pressure_relaxed" and ds.sizes["packing"] == 4
    assert np.all(ds.converged.values == 1) and np.all(ds.stress_residual.values <= 1e-10)
    assert np.allclose(ds.pressure.values, ds.pressure_target.values, rtol=1e-9)
    by_p = packings_by_pressure(ds, [1e-4, 1e-2])
    assert [len(v) for v in by_p.values()] == [2, 2]
    for k in range(ds.sizes["packing"]):
        p = packing_from_dataset(ds, k)
        assert np.array_equal(p.box.cell, ds.box_cell.values[k]) and np.array_equal(p.box.tilt, ds.box_tilt.values[k])
        assert not p.box.is_orthorhombic                   # the cell did shear
        P0 = float(ds.pressure_target.values[k])
        assert np.abs(stress_tensor(p) - P0 * np.eye(2)).max() <= 1e-10 * P0


def test_relaxed_chunks_cut_from_a_larger_phi_c_chunk_give_the_same_bits():
    """prelax_chunk_divisor: a relaxed-cell chunk of C(N) / k seeds reads the phi_c chunk (of its own
    alpha) that holds them, and relaxing a subset of seeds gives each seed the bits it gets in the
    whole chunk; seeds outside the ensemble and divisors that do not divide C(N) are refused."""
    from pathlib import Path

    import yaml

    from jamrepro.io.ensemble import make_ensemble, relax_ensemble
    from jamrepro.pipeline import plan
    cfg = yaml.safe_load((Path(__file__).resolve().parents[1] / "config" / "quick.yaml").read_text())
    cfg["prelax_chunk_divisor"] = {64: 2}
    plan.check_config(cfg)
    c = plan.chunk_size(cfg, 64)
    assert plan.chunk_size(cfg, 64, "prelax", 2.5) == c // 2 and plan.chunk_size(cfg, 128, "prelax") == plan.chunk_size(cfg, 128)
    refs = plan.chunk_refs(cfg, "prelax", "2d-bi", 2.5, 64, c)
    assert [(r.seed0, r.seed1) for r in refs] == [(0, c // 2), (c // 2, c)]
    for r in refs:
        src = r.phic()
        assert (src.seed0, src.seed1, src.alpha) == (0, c, 2.5)
        assert src.path == plan.phic_chunk_path(cfg, r.protocol, r.system, 2.5, r.n, r.seed0, r.seed1, "prelax")
    with pytest.raises(ValueError, match="prelax_chunk_divisor"):
        plan.chunk_size(dict(cfg, prelax_chunk_divisor={64: 3}), 64, "prelax")
    phic = make_ensemble(24, 2, [0, 1, 2], "phi_c")
    whole = relax_ensemble(phic, [1e-3])
    part = relax_ensemble(phic, [1e-3], seeds=range(1, 3))
    assert list(part.seed.values) == [1, 2]
    assert np.array_equal(part.position.values, whole.position.values[1:])
    assert np.array_equal(part.box_cell.values, whole.box_cell.values[1:])
    with pytest.raises(ValueError, match="seeds must lie"):
        relax_ensemble(phic, [1e-3], seeds=range(2, 5))
