"""NED/FRD <-> ENU/FLU conversions, checked both ways and against scipy's rotation algebra."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from auv_fsmc.core import frames as F
from auv_fsmc.core.kinematics import rotation_nb

angle = st.floats(-math.pi, math.pi)
pitch = st.floats(-1.5, 1.5)


def test_axis_swaps_are_involutions_and_match_the_matrices():
    p = (1.0, 2.0, 3.0)
    assert F.ned_to_enu(*p) == (2.0, 1.0, -3.0)
    assert F.enu_to_ned(*F.ned_to_enu(*p)) == p
    assert F.flu_to_frd(*F.frd_to_flu(*p)) == p
    np.testing.assert_array_equal(F.P_ENU_NED @ np.array(p), F.ned_to_enu(*p))
    np.testing.assert_array_equal(F.Q_FLU_FRD @ np.array(p), F.frd_to_flu(*p))


def test_compass_headings():
    # heading north (psi = 0) points along ENU +y: ENU yaw pi/2; heading east: ENU yaw 0
    for psi, yaw in ((0.0, math.pi / 2), (math.pi / 2, 0.0), (math.pi, -math.pi / 2), (-math.pi / 2, math.pi)):
        q = F.quat_enu_flu_from_euler_ned(0.0, 0.0, psi)
        yaw_q = Rotation.from_quat(q).as_euler("ZYX")[0]
        assert abs(math.remainder(yaw_q - yaw, 2 * math.pi)) < 1e-12
        assert abs(math.remainder(F.heading_ned_from_yaw_enu(yaw) - psi, 2 * math.pi)) < 1e-12


@given(angle, pitch, angle)
@settings(max_examples=300)
def test_quaternion_equals_the_composed_rotation(phi, theta, psi):
    """q(ENU<-FLU) is P_ENU_NED . R_nb . Q_FRD_FLU, computed independently with scipy."""
    R = F.P_ENU_NED @ rotation_nb(phi, theta, psi) @ F.Q_FLU_FRD
    R_q = Rotation.from_quat(F.quat_enu_flu_from_euler_ned(phi, theta, psi)).as_matrix()
    np.testing.assert_allclose(R_q, R, atol=1e-12)
    # and our R_nb is scipy's intrinsic ZYX rotation
    np.testing.assert_allclose(rotation_nb(phi, theta, psi),
                               Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix(), atol=1e-12)


@given(angle, pitch, angle)
@settings(max_examples=300)
def test_euler_round_trip(phi, theta, psi):
    q = F.quat_enu_flu_from_euler_ned(phi, theta, psi)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-12
    phi2, theta2, psi2 = F.euler_ned_from_quat_enu_flu(*q)
    R1, R2 = rotation_nb(phi, theta, psi), rotation_nb(phi2, theta2, psi2)
    np.testing.assert_allclose(R1, R2, atol=1e-9)
    assert -math.pi <= psi2 < math.pi


@given(st.lists(st.floats(-1e3, 1e3), min_size=3, max_size=3), angle, pitch, angle)
def test_body_vector_maps_consistently(v, phi, theta, psi):
    """A body FRD vector seen in NED equals the FLU vector seen in ENU, mapped back to NED."""
    v = np.array(v)
    ned = rotation_nb(phi, theta, psi) @ v
    q = F.quat_enu_flu_from_euler_ned(phi, theta, psi)
    enu = Rotation.from_quat(q).apply(np.array(F.frd_to_flu(*v)))
    np.testing.assert_allclose(F.enu_to_ned(*enu), ned, atol=1e-9 * (1 + np.abs(v).max()))


@given(angle, pitch, angle)
@settings(max_examples=300)
def test_the_ned_frd_convention_is_fossens_rotation(phi, theta, psi):
    """NED_FRD's quaternion is R_nb itself (scipy's ZYX), and its Euler angles come back."""
    q = F.NED_FRD.quat(phi, theta, psi)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), rotation_nb(phi, theta, psi), atol=1e-12)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(),
                               Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix(), atol=1e-12)
    back = F.NED_FRD.euler(*q)              # the same angles, roll and yaw up to a whole turn (-pi is pi)
    assert abs(math.remainder(back[0] - phi, 2 * math.pi)) < 1e-9 and abs(back[1] - theta) < 1e-9
    assert abs(math.remainder(back[2] - psi, 2 * math.pi)) < 1e-9


@given(angle, pitch, angle)
@settings(max_examples=200)
def test_both_conventions_describe_one_physical_state(phi, theta, psi):
    """The ENU/FLU quaternion is the NED/FRD one with the world and body axes swapped:
    R_enu_flu = P R_ned_frd Q; a body vector FRD is FLU after Q, a world vector ENU after P."""
    R_ned = Rotation.from_quat(F.NED_FRD.quat(phi, theta, psi)).as_matrix()
    R_enu = Rotation.from_quat(F.ENU_FLU.quat(phi, theta, psi)).as_matrix()
    np.testing.assert_allclose(R_enu, F.P_ENU_NED @ R_ned @ F.Q_FLU_FRD, atol=1e-12)
    v = (0.3, -1.2, 2.5)
    np.testing.assert_array_equal(F.ENU_FLU.body(*F.NED_FRD.body(*v)), F.Q_FLU_FRD @ np.array(v))
    np.testing.assert_array_equal(F.ENU_FLU.world(*F.NED_FRD.world(*v)), F.P_ENU_NED @ np.array(v))
    assert F.ENU_FLU.world(0.0, 0.0, 1.0)[2] == F.ENU_FLU.down and F.NED_FRD.world(0.0, 0.0, 1.0)[2] == F.NED_FRD.down
