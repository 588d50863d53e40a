"""Small builders shared by the tests."""
from auv_fsmc.core.nav import NavState


def nav(t=0.0, x=0.0, y=0.0, z=0.0, psi=0.0, u=0.0, v=0.0, w=0.0, r=0.0, phi=0.0, theta=0.0, p=0.0, q=0.0):
    return NavState(t, x, y, z, phi, theta, psi, u, v, w, p, q, r)
