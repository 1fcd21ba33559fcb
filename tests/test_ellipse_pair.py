"""The Perram–Wertheim contact function and the soft-ellipse pair law (model/ellipse_pair.py):
closed forms, a brute-force boundary solver, finite differences, the disc limit, the lam solver
at extreme aspect ratios, tangency."""
import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from jamrepro.model.ellipse_pair import (check_axes, contact_point, disc_lambda, pair_energy_gradient,
                                         pair_hessian, pw_contact, pw_lambda, shape_matrix)
from jamrepro.model.potentials import pair_energy, pair_force

RNG = np.random.default_rng(20261215)


def _sigma(r, e1, e2):
    """Contact distance r / sqrt(F) along r for ellipses e = (a, b, theta)."""
    F = pw_contact(r[0], r[1], *e1, *e2, -1.0)[0]
    return np.hypot(*r) / np.sqrt(F)


def _touching_distance(rhat, e1, e2):
    """Brute force: the distance t along rhat at which ellipse 2 (centre t rhat) touches ellipse 1
    (centre 0) from outside: the boundary of 2 in the quadratic form of 1, minimized by dense
    sampling and a bounded refinement, and a root in t of (its minimum = 1)."""
    a1, b1, t1 = e1
    a2, b2, t2 = e2
    Q1inv = np.linalg.inv(np.array(shape_matrix(a1, b1, t1))[[0, 1, 1, 2]].reshape(2, 2))
    R2 = np.array([[np.cos(t2), -np.sin(t2)], [np.sin(t2), np.cos(t2)]])

    def gmin(t):
        def g(phi):
            p = t * rhat + R2 @ np.array([a2 * np.cos(phi), b2 * np.sin(phi)])
            return p @ Q1inv @ p
        phis = np.linspace(0, 2 * np.pi, 4097)
        vals = [g(p) for p in phis]
        k = int(np.argmin(vals))
        res = minimize_scalar(g, bounds=(phis[max(k - 1, 0)], phis[min(k + 1, 4096)]), method="bounded",
                              options={"xatol": 1e-13})
        return min(res.fun, vals[k]) - 1.0

    # below b1 + b2 the inscribed circles overlap, so the boundary of 2 enters 1 (unless 2 swallowed 1,
    # which these sizes exclude: the brute force would then raise, not pass)
    return brentq(gmin, 0.999 * (b1 + b2), 2.0 * (a1 + a2), xtol=1e-14, rtol=1e-14)


def _random_pair(aspect, overlap=None):
    """Two bidisperse ellipses (minor semi-axes 0.5, 0.7; a = aspect b) at random orientations;
    with ``overlap``, placed along a random direction at (1 - overlap) times their contact distance."""
    e1 = (aspect * 0.5, 0.5, RNG.uniform(0, 2 * np.pi))
    e2 = (aspect * 0.7, 0.7, RNG.uniform(0, 2 * np.pi))
    phi = RNG.uniform(0, 2 * np.pi)
    rhat = np.array([np.cos(phi), np.sin(phi)])
    if overlap is None:
        return e1, e2, rhat
    return e1, e2, (1.0 - overlap) * _sigma(rhat, e1, e2) * rhat


def test_discs_closed_form():
    """Two discs: F = r^2/(R1 + R2)^2, lam* = R1/(R1 + R2), V and its gradient those of the disc law,
    no torque."""
    R1, R2 = 0.5, 0.7
    r = np.array([0.9, 0.3])
    F, gx, gy, g1, g2, lam = pw_contact(*r, R1, R1, 0.3, R2, R2, -1.1, -1.0)
    assert F == pytest.approx(r @ r / (R1 + R2) ** 2, rel=1e-15)
    assert lam == pytest.approx(R1 / (R1 + R2), rel=1e-15)
    assert abs(g1) < 1e-15 and abs(g2) < 1e-15          # rounding of cos^2 + sin^2 only
    for alpha in (2.0, 2.5, 1.5):
        v, dx, dy, d1, d2, _ = pair_energy_gradient(*r, R1, R1, 0.3, R2, R2, -1.1, alpha, 1.0, -1.0)
        rr = np.hypot(*r)
        delta = 1.0 - rr / (R1 + R2)
        assert v == pytest.approx(pair_energy(delta, alpha, 1.0), rel=1e-13)
        # force on 2 is -dV/dr = f rhat
        np.testing.assert_allclose(-np.array([dx, dy]), pair_force(delta, R1 + R2, alpha, 1.0) * r / rr, rtol=1e-13)


@pytest.mark.parametrize("name, r, t1, t2, sigma", [
    ("side by side", (0.0, 1.0), 0.0, 0.0, 0.5 + 0.7),              # b1 + b2
    ("end to end", (1.0, 0.0), 0.0, 0.0, 2.0 * (0.5 + 0.7)),        # a1 + a2
    ("T, 1 end on", (1.0, 0.0), 0.0, np.pi / 2, 2.0 * 0.5 + 0.7),   # a1 + b2
    ("T, 2 end on", (1.0, 0.0), np.pi / 2, 0.0, 0.5 + 2.0 * 0.7),   # b1 + a2
    ("rotated side by side", (-np.sin(0.7), np.cos(0.7)), 0.7, 0.7 + np.pi, 1.2),
])
def test_parallel_and_perpendicular_closed_form(name, r, t1, t2, sigma):
    """Aspect ratio 2: parallel and perpendicular pairs along their axes touch at sums of semi-axes."""
    e1, e2 = (1.0, 0.5, t1), (1.4, 0.7, t2)
    assert _sigma(np.array(r), e1, e2) == pytest.approx(sigma, rel=1e-14), name


@pytest.mark.parametrize("aspect", [1.05, 2.0, 4.0])
def test_contact_distance_against_brute_force(aspect):
    """sigma = r / sqrt(F) equals the touching distance of a brute-force boundary solver."""
    for _ in range(3):
        e1, e2, rhat = _random_pair(aspect)
        assert _sigma(rhat, e1, e2) == pytest.approx(_touching_distance(rhat, e1, e2), rel=1e-10)


def test_symmetries():
    """F is invariant under a rigid rotation of the pair and under swapping the ellipses (lam -> 1 - lam)."""
    e1, e2, r = _random_pair(1.7, overlap=0.05)
    F, _, _, _, _, lam = pw_contact(*r, *e1, *e2, -1.0)
    c, s = np.cos(0.9), np.sin(0.9)
    rr = np.array([c * r[0] - s * r[1], s * r[0] + c * r[1]])
    Fr = pw_contact(*rr, e1[0], e1[1], e1[2] + 0.9, e2[0], e2[1], e2[2] + 0.9, -1.0)[0]
    Fs, _, _, _, _, lam_s = pw_contact(*(-r), *e2, *e1, -1.0)
    assert Fr == pytest.approx(F, rel=1e-13)
    assert Fs == pytest.approx(F, rel=1e-13)
    assert lam_s == pytest.approx(1.0 - lam, abs=1e-13)


def _numeric_gradient(fun, q, h):
    """Fourth-order central differences (error ~ h^4 V^(5))."""
    g = np.zeros(q.size)
    for k in range(q.size):
        e = np.zeros(q.size)
        e[k] = h
        g[k] = (-fun(q + 2 * e) + 8 * fun(q + e) - 8 * fun(q - e) + fun(q - 2 * e)) / (12 * h)
    return g


@pytest.mark.parametrize("alpha", [2.0, 2.5, 1.5])
@pytest.mark.parametrize("aspect", [1.0 + 1e-3, 1.3, 2.5])
def test_gradient_against_finite_differences(alpha, aspect):
    """dV/d(rx, ry, theta_1, theta_2) (envelope theorem) against fourth-order central differences."""
    for _ in range(3):
        e1, e2, r = _random_pair(aspect, overlap=RNG.uniform(0.01, 0.1))
        q = np.array([r[0], r[1], e1[2], e2[2]])

        def V(qq):
            return pair_energy_gradient(qq[0], qq[1], e1[0], e1[1], qq[2], e2[0], e2[1], qq[3], alpha, 1.0, -1.0)[0]

        g = np.array(pair_energy_gradient(*r, *e1, *e2, alpha, 1.0, -1.0)[1:5])
        num = _numeric_gradient(V, q, 1e-4)
        np.testing.assert_allclose(g, num, rtol=1e-7, atol=1e-9 * np.abs(g).max())


def test_torque_is_lever_arm_to_the_contact_point():
    """The torque on each ellipse equals its lever arm to the Perram–Wertheim contact point crossed
    with the pair force on it."""
    for aspect in (1.2, 2.0, 3.0):
        e1, e2, r = _random_pair(aspect, overlap=0.03)
        v, dx, dy, d1, d2, lam = pair_energy_gradient(*r, *e1, *e2, 2.0, 1.0, -1.0)
        x0 = contact_point(*r, *e1, *e2, lam)               # relative to c_1
        f2 = -np.array([dx, dy])                             # force on ellipse 2; -f2 on 1
        tau1 = x0[0] * (-f2[1]) - x0[1] * (-f2[0])
        arm2 = x0 - r
        tau2 = arm2[0] * f2[1] - arm2[1] * f2[0]
        assert -d1 == pytest.approx(tau1, rel=1e-10, abs=1e-14)
        assert -d2 == pytest.approx(tau2, rel=1e-10, abs=1e-14)


@pytest.mark.parametrize("alpha", [2.0, 2.5])
def test_complex_step_hessian(alpha):
    """The complex-step Hessian against central differences of the analytic gradient, and symmetric;
    the affine part of a disc pair (aspect 1) in closed form: k n n^T + (V'/r)(I - n n^T)."""
    for aspect in (1.1, 2.0):
        e1, e2, r = _random_pair(aspect, overlap=0.05)
        H = pair_hessian(*r, *e1, *e2, alpha, 1.0, -1.0)
        q = np.array([r[0], r[1], e1[2], e2[2]])

        def grad(qq):
            return np.array(pair_energy_gradient(qq[0], qq[1], e1[0], e1[1], qq[2], e2[0], e2[1], qq[3],
                                                 alpha, 1.0, -1.0)[1:5])
        h = 1e-5
        num = np.array([(grad(q + h * e) - grad(q - h * e)) / (2 * h) for e in np.eye(4)])
        np.testing.assert_allclose(H, num, atol=1e-9 * np.abs(H).max())   # central differences: ~h^2
        assert np.array_equal(H, H.T)
    R1, R2, r = 0.5, 0.7, np.array([1.0, 0.4])
    H = pair_hessian(*r, R1, R1, 0.0, R2, R2, 0.0, alpha, 1.0, -1.0)
    rr = np.hypot(*r)
    n = r / rr
    delta = 1.0 - rr / (R1 + R2)
    k = (alpha - 1.0) * delta ** (alpha - 2.0) / (R1 + R2) ** 2
    t = -pair_force(delta, R1 + R2, alpha, 1.0) / rr
    np.testing.assert_allclose(H[:2, :2], k * np.outer(n, n) + t * (np.eye(2) - np.outer(n, n)), rtol=1e-12)
    assert np.abs(H[2:, :]).max() < 1e-14


def test_near_spherical_ellipses_are_discs():
    """Aspect 1 + 1e-6: at fixed centres each overlap exceeds the disc's by at most 1e-6 (the contact
    distance grows by at most a factor 1 + 1e-6), so V (~ delta^2) is within 2e-6/delta relative and
    |f| (~ delta / sigma) within 1e-6/delta + 1e-6 of the disc law's; torques ~ 1e-6 |f|.  (1e-6
    relative is impossible at first order: the shift is 1e-6 in delta, not in V.)"""
    rng = np.random.default_rng(7)
    delta = 1.0 - 1.15 / 1.2
    for _ in range(200):
        e1 = (0.5 * (1 + 1e-6), 0.5, rng.uniform(0, 2 * np.pi))
        e2 = (0.7 * (1 + 1e-6), 0.7, rng.uniform(0, 2 * np.pi))
        phi = rng.uniform(0, 2 * np.pi)
        r = 1.15 * np.array([np.cos(phi), np.sin(phi)])
        v, dx, dy, d1, d2, _ = pair_energy_gradient(*r, *e1, *e2, 2.0, 1.0, -1.0)
        v0 = pair_energy(delta, 2.0, 1.0)
        assert 0.0 <= v - v0 <= 2.01e-6 / delta * v0
        f = pair_force(delta, 1.2, 2.0, 1.0)
        assert abs(np.hypot(dx, dy) - f) <= 1.01 * (1e-6 / delta + 1e-6) * f
        assert max(abs(d1), abs(d2)) < 1e-6 * f


@pytest.mark.parametrize("eps", [1e-8, 3.0])
def test_lambda_solver_at_extreme_aspect_ratios(eps):
    """The bracketed Newton finds the maximizer of f at aspect ratios 1 + 1e-8 and 4 in at most 12
    iterations: f'(lam*) vanishes to rounding (|f'/f''| < 1e-14) and lam* agrees with a bounded
    scalar maximization of f; also a pair whose lam* sits near the end of the bracket (one ellipse
    far larger than the other, where Newton alone is poor: pw85's documentation)."""
    from jamrepro.model.ellipse_pair import _f_derivatives
    rng = np.random.default_rng(11)

    def check(r, P, Q, max_it):
        lam, it = pw_lambda(r[0], r[1], *P, *Q, disc_lambda(r[0], r[1], *P, *Q))
        assert it <= max_it and 0.0 < lam < 1.0
        _, f1, f2, _, _ = _f_derivatives(lam, r[0], r[1], *P, *Q)
        assert abs(f1 / f2) < 1e-14
        best = minimize_scalar(lambda t: -_f_derivatives(t, r[0], r[1], *P, *Q)[0], bounds=(0, 1),
                               method="bounded", options={"xatol": 1e-12})
        assert lam == pytest.approx(best.x, abs=1e-6)        # f is flat at its maximum: x to ~sqrt(eps)
        assert _f_derivatives(lam, r[0], r[1], *P, *Q)[0] >= -best.fun * (1 - 1e-12)   # f to its rounding

    for _ in range(100):
        P = shape_matrix((1 + eps) * 0.5, 0.5, rng.uniform(0, 2 * np.pi))
        Q = shape_matrix((1 + eps) * 0.7, 0.7, rng.uniform(0, 2 * np.pi))
        check(rng.normal(size=2), P, Q, 12)
    check(np.array([2.0, 1.0]), shape_matrix(50.0, 0.5, 0.3), shape_matrix(0.01, 0.01, 0.0), 60)


def test_rotation_through_tangency():
    """Turning ellipse 2 through tangency: F passes 1 once, V > 0 only on the overlapping side, and V
    and its torque go to zero continuously there (alpha = 2: V ~ (1 - sqrt F)^2)."""
    e1 = (1.0, 0.5, 0.0)
    r = np.array([2.0, 0.0])     # end to end (theta = 0) they touch at 2.4, as a T (pi/2) at 1.7
    thetas = np.linspace(0.0, np.pi / 2, 2001)
    out = np.array([pair_energy_gradient(*r, *e1, 1.4, 0.7, t, 2.0, 1.0, -1.0)[:5] for t in thetas])
    F = np.array([pw_contact(*r, *e1, 1.4, 0.7, t, -1.0)[0] for t in thetas])
    cross = np.flatnonzero(np.diff(np.sign(F - 1.0)))
    assert cross.size == 1
    assert np.all((out[:, 0] > 0) == (F < 1.0))
    k = cross[0]
    assert out[k, 0] < 1e-6 and out[k + 1, 0] < 1e-6
    assert abs(out[k, 4]) < 1e-3 and abs(out[k + 1, 4]) < 1e-3
    # on the far side nothing acts
    assert np.all(out[F >= 1.0, 1:] == 0.0)


def test_near_tangent_pairs():
    """Pairs with F within 1e-12 of 1: the overlap sigma - r is resolved to rounding (F scales as r^2
    along a fixed direction), it agrees with the brute-force touching distance, and V is tiny but
    positive."""
    for aspect in (1.3, 2.5):
        e1, e2, rhat = _random_pair(aspect)
        sig = _sigma(rhat, e1, e2)
        r = (1.0 - 1e-12) * sig * rhat
        F = pw_contact(*r, *e1, *e2, -1.0)[0]
        assert (1.0 - F) == pytest.approx(1.0 - (1.0 - 1e-12) ** 2, rel=1e-3)   # F = (r / sigma)^2
        # independently: the brute-force touching distance t (to ~1e-14 relative, its brentq xtol)
        t = _touching_distance(rhat, e1, e2)
        assert (1.0 - F) == pytest.approx(1.0 - (np.hypot(*r) / t) ** 2, abs=5e-14)
        v = pair_energy_gradient(*r, *e1, *e2, 2.0, 1.0, -1.0)[0]
        assert v == pytest.approx(0.5 * 1e-24, rel=1e-3)


def test_axes_validation():
    with pytest.raises(ValueError, match="b > 0"):
        check_axes([1.0], [0.0])
    with pytest.raises(ValueError, match="a >= b"):
        check_axes([0.4], [0.5])
