import numpy as np
import pytest

from jamrepro.protocols.jamming import find_phi_c, random_packing


@pytest.fixture(scope="session")
def jammed_2d():
    """phi_c packing of a 2D N=256 bidisperse harmonic system (seed 1)."""
    return find_phi_c(random_packing(256, 2, 0.86, 1))


@pytest.fixture(scope="session")
def jammed_3d():
    """phi_c packing of a 3D N=256 monodisperse harmonic system (seed 1)."""
    return find_phi_c(random_packing(256, 3, 0.66, 1))


def numerical_forces(energy, x, h=1e-6):
    """-dE/dx by central differences."""
    g = np.zeros(x.size)
    for k in range(x.size):
        xp = x.copy().ravel(); xp[k] += h
        xm = x.copy().ravel(); xm[k] -= h
        g[k] = -(energy(xp.reshape(x.shape)) - energy(xm.reshape(x.shape))) / (2 * h)
    return g.reshape(x.shape)
