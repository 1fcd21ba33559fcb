"""Bit identity across refactors: phi_c packings, Delta phi ladders, the double-double polish,
moduli and modes equal, to the last bit, the reference files that tests/data/make_reference.py
wrote at commit fc54a13 (before the model-seam refactor), regenerated on 2026-12-18 (issue 14)
with the code of that day: the fresh install of that day (``reference_env.json``) no longer
reproduced the fc54a13 bits with unchanged code (LAPACK/SuperLU-level results, omega, moduli,
Newton steps, moved by 1e-29 to 1e-15, and through the phi_c search's Newton steps two packings
moved), and the Hernian path of ``extra_arrays`` changed by design (the continuation of
``solvers.minimize``).  Bits are a property of the code *and* the library builds, so the files
pin both: in another environment (other numpy, scipy, numba or llvmlite versions, or another host
CPU: numba compiles for the host's instruction set, and on 2026-12-21 a znver4 host moved the
double-double polish by 1e-29 and two phi_c searches into other basins with the code of e9f5411
unchanged) the test is skipped with the versions named; regenerate the files there to use it.
Regenerated on 2026-12-21 with the code of e9f5411 on that host.

One count differs, pinned exactly: the FIRE steps of the phi_c search, whose bracketing trials
stop as soon as their energy is below the band (issue 12) instead of creeping on to two decades
below it; every trial ends on the same side of the band, so the packings are the same.
The phi_c search's minimizations are Newton-polished here as they were then
(``jamming.SEARCH_NEWTON = True``); the default since issue 12 (FIRE only for harmonic contacts)
lands some seeds in other basins and is checked statistically in tests/test_protocols.py."""
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).parent / "data"
spec = importlib.util.spec_from_file_location("make_reference", DATA / "make_reference.py")
make_reference = importlib.util.module_from_spec(spec)
spec.loader.exec_module(make_reference)


def _environment() -> dict:
    import llvmlite
    import llvmlite.binding
    import numba
    import scipy
    return {"numpy": np.__version__, "scipy": scipy.__version__, "numba": numba.__version__,
            "llvmlite": llvmlite.__version__, "cpu": llvmlite.binding.get_host_cpu_name()}


PINNED = json.loads((DATA / "reference_env.json").read_text())
pytestmark = pytest.mark.skipif(
    any(PINNED[k] != v for k, v in _environment().items()),
    reason=f"reference bits pinned on {PINNED}, this environment is {_environment()}: "
           "regenerate with python tests/data/make_reference.py")


#: the one case whose phi_c search now takes fewer FIRE steps (31980 at fc54a13; 33804 and 30207
#: on the 2026-12-18 install; 31980 and 29818 on the znver4 host of reference_env.json)
PHIC_FIRE_STEPS_NOW = {(2, 2.5, 64, 0): 29818}


@pytest.fixture(autouse=True)
def newton_in_the_search(monkeypatch):
    import jamrepro.protocols.jamming as jamming
    monkeypatch.setattr(jamming, "SEARCH_NEWTON", True)


@pytest.mark.parametrize("case", make_reference.CASES, ids=lambda c: f"{c[0]}d-a{c[1]:g}-N{c[2]}-s{c[3]}")
def test_bit_identical_to_reference(case):
    dim, alpha, n, seed, _ = case
    ref = np.load(DATA / f"reference_{dim}d_a{alpha:g}_N{n}_s{seed}.npz")
    now = make_reference.case_arrays(*case)
    assert sorted(now) == sorted(ref.files)
    for key in ref.files:
        a, b = np.asarray(now[key]), ref[key]
        assert a.shape == b.shape, key
        if key == "phic_fire_steps":     # the trials' earlier stop (issue 12), pinned exactly
            assert a == PHIC_FIRE_STEPS_NOW.get(case[:4], b), (key, a, b)
            continue
        assert np.array_equal(a, b, equal_nan=True), f"{key} differs: max |diff| {np.nanmax(np.abs(a - b)):.3g}"


def test_bit_identical_extra_paths():
    """The pressure protocol, a sheared box, the Hernian law and the io ensemble pipeline."""
    ref = np.load(DATA / "reference_extra.npz")
    now = make_reference.extra_arrays()
    assert sorted(now) == sorted(ref.files)
    for key in ref.files:
        a, b = np.asarray(now[key]), ref[key]
        assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), key
