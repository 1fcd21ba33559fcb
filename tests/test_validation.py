"""Bad input raises ValueError naming the parameter and its allowed range."""
import numpy as np
import pytest

from jamrepro import Box, Packing, minimize, random_packing
from jamrepro.io.ensemble import make_ensemble


@pytest.mark.parametrize("kwargs,match", [
    (dict(n=1, dim=2, phi=0.8), r"N .* >= 2"),
    (dict(n=16, dim=2, phi=0.0), r"phi .* \(0, 1\)"),
    (dict(n=16, dim=2, phi=-0.3), r"phi .* \(0, 1\)"),
    (dict(n=16, dim=2, phi=0.8, alpha=1.0), r"alpha .* > 1"),
    (dict(n=16, dim=4, phi=0.8), r"dim must be 2 or 3"),
    (dict(n=16, dim=1, phi=0.8), r"dim must be 2 or 3"),
])
def test_random_packing_rejects(kwargs, match):
    with pytest.raises(ValueError, match=match):
        random_packing(seed=0, **kwargs)


def test_packing_rejects_bad_arrays():
    box = Box.cubic(10.0, 2)
    x = np.random.default_rng(0).random((8, 2)) * 10
    with pytest.raises(ValueError, match="radii must be finite and > 0"):
        Packing(x, -np.ones(8) * 0.5, box)
    bad = x.copy(); bad[3, 1] = np.nan
    with pytest.raises(ValueError, match="positions must be finite"):
        Packing(bad, np.full(8, 0.5), box)
    bad[3, 1] = np.inf
    with pytest.raises(ValueError, match="positions must be finite"):
        Packing(bad, np.full(8, 0.5), box)
    with pytest.raises(ValueError, match="N .* >= 2"):
        Packing(x[:1], np.full(1, 0.5), box)
    with pytest.raises(ValueError, match="box lengths must be at least two largest diameters"):
        Packing(x, np.full(8, 0.5), Box.cubic(1.5, 2))
    with pytest.raises(ValueError, match=r"alpha .* > 1"):
        Packing(x, np.full(8, 0.5), box, alpha=0.5)


def test_box_and_minimizer_reject():
    with pytest.raises(ValueError, match="shear strain must lie in"):
        Box.cubic(10.0, 2, shear=0.9)
    with pytest.raises(ValueError, match="lengths must be finite and > 0"):
        Box(np.array([10.0, -1.0]))
    p = random_packing(16, 2, 0.8, seed=0)
    with pytest.raises(ValueError, match="tol must be > 0"):
        minimize(p, tol=0.0)
    with pytest.raises(ValueError, match="criterion must be one of"):
        minimize(p, criterion="energy")


def test_ensemble_rejects():
    with pytest.raises(ValueError, match="protocol must be one of"):
        make_ensemble(16, 2, [0], protocol="shake")
    with pytest.raises(ValueError, match="size_distribution must be one of"):
        make_ensemble(16, 2, [0], protocol="phi_c", size_distribution="tridisperse")
    with pytest.raises(ValueError, match="needs a non-empty list of values"):
        make_ensemble(16, 2, [0], protocol="delta_phi")
