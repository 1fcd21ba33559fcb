"""The one convergence rule of minimize and minimize_enthalpy (solvers.convergence)."""
from types import SimpleNamespace

import numpy as np
import pytest

from jamrepro.solvers.convergence import Convergence


def _m(res, fmax, fbar, floor):
    return SimpleNamespace(res=res, fmax=fmax, fbar=fbar, floor=floor)


def test_the_relative_target_is_tol_or_floor_factor_floors():
    c = Convergence(1e-12, "relative", 10.0, stress_tol=1e-9)
    assert c.target(1e-14) == 1e-12                 # tol above ten floors
    assert c.target(1e-12) == 1e-11                 # ten floors above tol
    assert c.target(np.inf) == 1e-12                # no contacts: no floor
    assert c.stress_target(1e-11) == 1e-9 and c.stress_target(1e-9) == 1e-8
    assert c.stress_target(np.inf) == 1e-9
    assert Convergence(1e-9, "absolute").target(1.0) == 1e-9     # absolute: tol whatever the floor


def test_fire_stops_at_the_newton_switch_or_the_target_in_force_units():
    m = _m(res=1.0, fmax=1.0, fbar=0.5, floor=1e-13)
    rel = Convergence(1e-12)
    assert rel.fire_tol(m, 1e-4, newton=True) == 1e-4 * 0.5
    assert rel.fire_tol(m, 1e-4, newton=False) == 1e-12 * 0.5
    assert rel.fire_tol(_m(1, 1, 0.5, 1e-10), 1e-12, newton=True) == 1e-9 * 0.5   # ten floors > switch
    ab = Convergence(1e-9, "absolute")
    assert ab.fire_tol(m, 1e-4, newton=True) == 0.5e-4 and ab.fire_tol(m, 1e-4, newton=False) == 1e-9


def test_done_and_newtons_own_aim():
    c = Convergence(1e-12, floor_factor=10.0)
    at = _m(res=5e-13, fmax=0.0, fbar=1.0, floor=1e-13)      # ten floors = 1e-12: done
    assert c.done(at)
    near = _m(res=5e-12, fmax=0.0, fbar=1.0, floor=1e-12)    # below ten floors, above one
    assert c.done(near) and not c.done(near, floor_factor=1.0)
    assert not c.done(_m(res=2e-11, fmax=0.0, fbar=1.0, floor=1e-12))
    ab = Convergence(1e-9, "absolute", 10.0)
    assert ab.done(_m(res=1.0, fmax=1e-9, fbar=1.0, floor=1.0)) and not ab.done(_m(0.0, 2e-9, 1.0, 0.0))
    assert c.done(_m(res=0.0, fmax=0.0, fbar=0.0, floor=np.inf))              # no contacts: balanced
    assert c.done(_m(res=1e-12, fmax=0.0, fbar=1.0, floor=np.nan))             # NaN floor: tol alone
    assert not c.done(_m(res=2e-12, fmax=0.0, fbar=1.0, floor=np.nan))


def test_the_absolute_criterion_accepts_the_float64_floor_only_below_it_in_both_measures():
    ab = Convergence(1e-15, "absolute", 10.0)
    assert ab.at_floor(_m(res=5e-13, fmax=5e-13, fbar=1.0, floor=1e-13))
    assert not ab.at_floor(_m(res=5e-12, fmax=5e-13, fbar=1.0, floor=1e-13))
    assert not ab.at_floor(_m(res=0.0, fmax=0.0, fbar=0.0, floor=1e-13))          # no contacts
    assert not Convergence(1e-15, "relative").at_floor(_m(5e-13, 5e-13, 1.0, 1e-13))
    assert ab.measure == "fmax" and Convergence(1e-12).measure == "res"


@pytest.mark.parametrize("kw, name", [(dict(tol=0.0), "tol"), (dict(tol=np.nan), "tol"),
                                      (dict(tol=None), "tol"), (dict(tol="1e-12"), "tol"),
                                      (dict(tol=1e-12, criterion="rms"), "criterion"),
                                      (dict(tol=1e-12, floor_factor=0.5), "floor_factor"),
                                      (dict(tol=1e-12, stress_tol=-1.0), "stress_tol")])
def test_a_bad_rule_is_refused_naming_its_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        Convergence(**kw)
