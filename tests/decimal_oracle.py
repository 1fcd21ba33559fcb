"""Independent 40-digit check of the double-double polish (tests only)."""
from jamrepro.geometry.neighbors import pair_list


def residual_decimal(p, xh, xl, ratt, digits: int = 40) -> float:
    """Independent check: the relative residual recomputed with Python's decimal at ``digits`` digits."""
    from decimal import Decimal, getcontext
    getcontext().prec = digits
    L = [Decimal(float(v)) for v in p.box.lengths]
    n, d = xh.shape
    X = [[Decimal(float(xh[i, a])) + Decimal(float(xl[i, a])) for a in range(d)] for i in range(n)]
    pi, pj = pair_list(xh + xl, p.box.lengths, 0.0, 2.0 * p.radii.max() + 0.1)
    F = [[Decimal(0)] * d for _ in range(n)]
    fsum, m = Decimal(0), 0
    alpha = Decimal(str(p.alpha))
    for i, j in zip(pi.tolist(), pj.tolist()):
        u = []
        for a in range(d):
            v = X[j][a] - X[i][a]
            v -= L[a] * Decimal(round(float(v / L[a])))
            u.append(v)
        r = sum(v * v for v in u).sqrt()
        sig = Decimal(float(p.radii[i])) + Decimal(float(p.radii[j]))
        if r >= sig:
            continue
        delta = 1 - r / sig
        fm = Decimal(float(p.eps)) / sig * delta ** (alpha - 1)
        fsum += fm
        m += 1
        for a in range(d):
            F[i][a] -= fm * u[a] / r
            F[j][a] += fm * u[a] / r
    fbar = fsum / m
    worst = max((sum(c * c for c in F[i]).sqrt() for i in range(n) if not ratt[i]), default=Decimal(0))
    return float(worst / fbar)
