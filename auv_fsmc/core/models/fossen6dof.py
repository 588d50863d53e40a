"""The vectorial 6-DOF model of eq. 1-2 (Fossen 2011):

    eta' = J(eta) nu                                               (eq. 1)
    M nu' + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta)
          = tau + d + M_A nu_c'                                    (eq. 2)

M = M_RB + M_A; C_RB and C_A are built from M_RB and M_A with Fossen's skew-symmetric
parametrisation (m2c, Thm 3.2), which for a diagonal M_A equals the seed's C_A up to its
printed sign of the (3,4) entry (the seed's matrix is not skew there: a typo).
D(nu_r) = diag(D_lin) + diag(D_quad)|nu_r|. Lifting surfaces (core/fins.py: the hull's lift and
the control fins, if the vehicle file has them) add their wrench, computed from nu_r at each
surface, with the fin deflections `delta` held over the step (0 without fins).
g(eta) is Fossen's eq. 4.6 (the seed prints cos(theta)cos(phi) where the yaw row has
cos(theta)sin(phi): a typo). nu_r = nu - nu_c
with nu_c the water current in body axes; for a current constant in NED,
nu_c' = -S(omega) nu_c (linear part).

State x = (eta, nu): 12 numbers (a tuple in the fast path; `deriv_matrix` takes arrays).
`deriv` evaluates eq. 2 in plain floats with C(nu) nu formed directly as cross products,
C(nu) nu = [-a x nu_2; -a x nu_1 - b x nu_2] with [a; b] = M nu (the m2c parametrisation),
which is several times faster than forming the 6x6 matrices per stage; `deriv_matrix` is the
same equation in matrix form, kept as the readable reference (tests hold the two equal).
"""
import math

import numpy as np

from .. import kernels
from ..fins import flow_jacobian, surface_table
from ..kinematics import euler_rate_matrix, rotation_nb, skew
from ..nav import NavState
from ..vehicle import rigid_body_mass


def m2c(M, nu):
    """C(nu) of a symmetric 6x6 inertia M: skew-symmetric Coriolis-centripetal matrix."""
    a = M[:3, :3] @ nu[:3] + M[:3, 3:] @ nu[3:]
    b = M[3:, :3] @ nu[:3] + M[3:, 3:] @ nu[3:]
    C = np.zeros((6, 6))
    Sa = skew(a)
    C[:3, 3:] = -Sa
    C[3:, :3] = -Sa
    C[3:, 3:] = -skew(b)
    return C


_PY = kernels.load("python", "six")
_coriolis = _PY.coriolis       # C(nu) nu (kernels/six.py)


def _scalar_six():
    """The scalar kernel binding (numba where installed: bit for bit the python binding's, test/test_kernels.py)
    for the once-a-step stiffness bounds; resolved when a model is built, not at import, so that a bad
    AUV_FSMC_KERNELS is named by the command that reads it."""
    return kernels.load(kernels.scalar_name(), "six")


class Fossen6DOFModel:
    n = 12
    name = "fossen6dof"

    def __init__(self, vehicle):
        if vehicle.six is None:
            from ..errors import ConfigError
            raise ConfigError(f"model = 'fossen6dof' needs a vehicle file with a rigid_body section; "
                              f"{vehicle.source} has none")
        self.p = vehicle.six
        self._sc = _scalar_six()
        self._compiled_p = None           # step_params' constant part for the numba binding
        self.M_RB = rigid_body_mass(self.p)
        self.M_A = self.p.M_A
        self.M = self.M_RB + self.M_A
        self.M_inv = np.linalg.inv(self.M)
        # plain-float copies for the fast path
        self._MRB = [list(map(float, row)) for row in self.M_RB]
        self._MA = [list(map(float, row)) for row in self.M_A]
        self._Minv = [list(map(float, row)) for row in self.M_inv]
        self._Dl = list(map(float, self.p.D_lin))
        self._Dq = list(map(float, self.p.D_quad))
        p = self.p
        self._gW = (float(p.W), float(p.B), *map(float, p.r_g), *map(float, p.r_b))
        self._Mdiag = [float(self.M[i, i]) for i in range(6)]
        k_rp = abs(p.r_g[2] * p.W - p.r_b[2] * p.B)
        self._w_restoring = math.sqrt(k_rp / min(self._Mdiag[3], self._Mdiag[4]))
        self.fins = tuple(vehicle.fins)
        self.surfaces = tuple(vehicle.hull_lift) + self.fins     # the hull's first, then the fins
        self._surf, self._rows = surface_table(self.surfaces)
        self._no_delta = (0.0,) * len(self._surf)
        self._n_hull = sum(self._rows[:len(vehicle.hull_lift)])
        fin_rows = self._rows[len(self._rows) - len(self.fins):] if self.fins else ()
        self._half_fin = (-1,) * self._n_hull + tuple(j for j, k in enumerate(fin_rows) for _ in range(k))
        self._angles = (None, self._no_delta)       # (fins' angles, every half's) of the last call
        # the surfaces' rate per m/s of flow: their Jacobian is -L |u| J J^T with J = [n; r x n], and the largest
        # eigenvalue of M^-1 times a sum of such terms is at most its trace, sum L J^T M^-1 J
        # (for a surface whose flow is the CB's, -L |u| J K^T with K = [n; 0]: |K| <= |J|, so the bound holds)
        J = [(L, np.concatenate((n, np.cross(r, n))), flow_jacobian(s, r)) for s in self.surfaces
             for r, n, L in s.halves()]
        self._lift_rate = float(sum(L * j @ self.M_inv @ j for L, j, _ in J))
        self._lift_JJ = sum((L * np.outer(j, kv) for L, j, kv in J), np.zeros((6, 6)))
        # C(nu) nu is quadratic in nu, so its Jacobian is linear: sum_k nu_k G_k, G_k the Jacobian at e_k
        eye = np.eye(6)
        c_of = lambda n: np.add(_coriolis(self._MRB, n), _coriolis(self._MA, n))  # noqa: E731
        self._G = np.array([[c_of(eye[k] + eye[j]) - c_of(eye[k] - eye[j]) for j in range(6)]
                            for k in range(6)]).transpose(0, 2, 1) / 2.0        # G[k][:, j] = dc/dnu_j at e_k
        # kernels/six.py's p
        self.coefficients = (tuple(map(tuple, self._MRB)), tuple(map(tuple, self._MA)), tuple(map(tuple, self._Minv)),
                             tuple(self._Dl), tuple(self._Dq), self._gW, tuple(self._Mdiag), float(self._w_restoring),
                             float(self._lift_rate), tuple(tuple(map(tuple, Gk)) for Gk in self._G.tolist()),
                             tuple(map(tuple, self._lift_JJ.tolist())))

    def restoring(self, eta):
        """g(eta), Fossen 2011 eq. 4.6."""
        p = self.p
        W, B = p.W, p.B
        xg, yg, zg = p.r_g
        xb, yb, zb = p.r_b
        cf, sf = math.cos(eta[3]), math.sin(eta[3])
        ct, st = math.cos(eta[4]), math.sin(eta[4])
        return np.array([
            (W - B) * st,
            -(W - B) * ct * sf,
            -(W - B) * ct * cf,
            -(yg * W - yb * B) * ct * cf + (zg * W - zb * B) * ct * sf,
            (zg * W - zb * B) * st + (xg * W - xb * B) * ct * cf,
            -(xg * W - xb * B) * ct * sf - (yg * W - yb * B) * st,
        ])

    def potential_energy(self, eta):
        """Potential of weight and buoyancy [J] (NED: z down), whose gradient gives g(eta)."""
        eta = np.asarray(eta, dtype=float)
        p = self.p
        R = rotation_nb(eta[3], eta[4], eta[5])
        return -p.W * (eta[2] + R[2] @ p.r_g) + p.B * (eta[2] + R[2] @ p.r_b)

    def surface_angles(self, delta):
        """Deflections of every lifting half (hull 0) from the fins' angles [rad] (None: all 0); the
        last tuple's are kept, as RK4 asks four times a step for the same angles."""
        if delta is None or not self.fins:
            return self._no_delta
        if delta is self._angles[0]:     # the same tuple (immutable) as last time
            return self._angles[1]
        out = tuple(0.0 if j < 0 else float(delta[j]) for j in self.surface_fins())
        if type(delta) is tuple:
            self._angles = (delta, out)
        return out

    def surface_fins(self):
        """Per lifting half (surface_table's rows) the index of the fin it belongs to, -1 for the hull's: the
        map that surface_angles and kernels/six.py's six_surface_angles apply."""
        return self._half_fin

    def deriv(self, t, x, tau, d, vc_ned=(0.0, 0.0, 0.0), delta=None):
        """Eq. 1-2 in plain floats (kernels/six.py: six_rates, or six_surface_rates with the surfaces'
        wrench). x: 12 components; tau, d: 6 generalized FRD forces; delta: the fins' angles [rad] (None: 0)."""
        if self._surf:
            return _PY.six_surface_rates(x, tau, d, vc_ned, self.coefficients, self._surf, self.surface_angles(delta))
        return _PY.six_rates(x, tau, d, vc_ned, self.coefficients)

    def step_params(self, dt, delta=None, compiled=False):
        """kernels/six.py's p for a step of dt [s] with the fins at `delta` [rad] (None: 0): the coefficients, dt,
        the surfaces' rows, every half's angle and whether there are surfaces; matrices as arrays for the numba
        binding (`compiled`)."""
        if not compiled:
            base = self.coefficients
            surf = (self._surf, self.surface_angles(delta), True) if self._surf else _PY.NO_SURFACES
        else:
            if self._compiled_p is None:
                arr = lambda c: np.array(c, dtype=float)    # noqa: E731
                c = self.coefficients
                table = arr(self._surf) if self._surf else arr(_PY.NO_SURFACES[0])
                self._compiled_p = (tuple(arr(m) for m in c[:3]) + c[3:9] + (arr(c[9]), arr(c[10])), table)
            base, table = self._compiled_p
            surf = ((table, np.array(self.surface_angles(delta), dtype=float), True) if self._surf else
                    (table, np.zeros(1), False))
        return base + (float(dt),) + surf

    def deriv_matrix(self, t, x, tau, d, vc_ned=(0.0, 0.0, 0.0), delta=None):
        """Eq. 1-2 in matrix form (numpy): the readable reference of `deriv`."""
        x = np.asarray(x, dtype=float)
        eta, nu = x[:6], x[6:]
        R = rotation_nb(eta[3], eta[4], eta[5])
        eta_dot = np.empty(6)
        eta_dot[:3] = R @ nu[:3]
        eta_dot[3:] = euler_rate_matrix(eta[3], eta[4]) @ nu[3:]
        nu_c = np.zeros(6)
        nu_c[:3] = R.T @ np.asarray(vc_ned, dtype=float)
        nu_r = nu - nu_c
        nu_c_dot = np.zeros(6)
        nu_c_dot[:3] = -np.cross(nu[3:], nu_c[:3])
        damping = (self.p.D_lin + self.p.D_quad * np.abs(nu_r)) * nu_r
        rhs = (np.asarray(tau, dtype=float) + np.asarray(d, dtype=float) + self.M_A @ nu_c_dot
               - m2c(self.M_RB, nu) @ nu - m2c(self.M_A, nu_r) @ nu_r - damping - self.restoring(eta))
        halves = [(h, s.flow_at_origin) for s in self.surfaces for h in s.halves()]
        for ((r, n, L), at_cb), dl in zip(halves, self.surface_angles(delta)):   # F = L |u_s| (u_s delta - n.v_s) n at r
            r, n = np.array(r), np.array(n)
            v_s = nu_r[:3] + (0.0 if at_cb else np.cross(nu_r[3:], r))
            F = L * abs(v_s[0]) * (v_s[0] * dl - n @ v_s) * n
            rhs += np.concatenate((F, np.cross(r, F)))
        return np.concatenate([eta_dot, self.M_inv @ rhs])

    def stiffness(self, x, vc_ned=(0.0, 0.0, 0.0), force=(0.0,) * 6):
        """An estimate of the largest rate of the dynamics over a step [1/s]: per DOF i the
        damping's (D_lin + 2 D_quad |nu_r|)_i / M_ii at the larger of each speed now and the terminal
        speed the held force |tau| + |d| drives it to, plus the Coriolis couplings
        sum_k M_kk |nu_k| / M_ii at the speeds now, and the restoring frequency sqrt(k / M_ii) of roll and
        pitch (k = |z_g W - z_b B|: an oscillation, where RK4's stability limit is about 2.8 too), plus the
        lifting surfaces' sum L J^T M^-1 J times the largest flow speed (a bound of their eigenvalues).
        kernels/six.py's six_stiffness."""
        return self._sc.six_stiffness(x, vc_ned, force, self.coefficients)

    def stiffness_tight(self, x, vc_ned=(0.0, 0.0, 0.0), force=(0.0,) * 6):
        """A tighter bound than `stiffness`, for when that one asks for sub-steps (on a vehicle with a small
        roll inertia its Coriolis term is pessimistic by 50x): |M^-1 (dC(nu)nu/dnu + D(nu) + lift)|_inf, the
        Coriolis Jacobian sum_k nu_k G_k (exact: C(nu)nu is quadratic), at the speeds of `stiffness`
        (now, or the terminal speeds the held force drives them to), plus the restoring frequency."""
        return self._sc.six_stiffness_tight(x, vc_ned, force, self.coefficients)      # kernels/six.py

    def initial_state(self, eta, nu):
        return tuple(float(v) for v in eta) + tuple(float(v) for v in nu)

    def nav(self, t, x):
        return NavState(*_PY.six_odometry(t, tuple(float(a) for a in x)))

    def kinetic_energy(self, x):
        nu = np.asarray(x[6:], dtype=float)
        return 0.5 * nu @ self.M @ nu
