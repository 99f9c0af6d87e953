"""NED/FRD <-> ENU/FLU conversions, quaternions and the message converters round-trip."""
import math

import numpy as np
import pytest
from sensor_msgs.msg import NavSatFix, NavSatStatus

from glider_msgs_py import convert, frames
from glider_msgs_py.geodesy import Datum

ANGLES = [(0.0, 0.0, 0.0), (0.3, -0.4, 1.2), (-1.0, 0.7, -2.9), (0.1, 1.3, 3.1)]


def test_vector_conversions_are_involutions_and_match_axes():
    north = np.array([1.0, 0.0, 0.0])
    assert np.allclose(frames.ned_to_enu(north), [0.0, 1.0, 0.0])       # north is ENU +y
    assert np.allclose(frames.ned_to_enu([0, 0, 5.0]), [0, 0, -5.0])   # 5 m deep is z = -5
    assert np.allclose(frames.frd_to_flu([0, 1.0, 0]), [0, -1.0, 0])   # starboard is -y (left)
    v = np.random.default_rng(0).normal(size=(10, 3))
    assert np.allclose(frames.enu_to_ned(frames.ned_to_enu(v)), v)
    assert np.allclose(frames.flu_to_frd(frames.frd_to_flu(v)), v)


@pytest.mark.parametrize('phi,theta,psi', ANGLES)
def test_rotation_matrix_frame_change(phi, theta, psi):
    r_ned = frames.rotation_zyx(phi, theta, psi)
    roll, pitch, yaw = frames.euler_ned_to_flu(phi, theta, psi)
    r_enu = frames.rotation_zyx(roll, pitch, yaw)
    assert np.allclose(r_enu, frames.NED_TO_ENU @ r_ned @ frames.FRD_TO_FLU, atol=1e-12)
    assert np.allclose(frames.euler_from_rotation(r_ned), (phi, theta, psi), atol=1e-12)


@pytest.mark.parametrize('phi,theta,psi', ANGLES)
def test_quaternion_round_trip(phi, theta, psi):
    q = frames.quaternion_enu_flu_from_ned(phi, theta, psi)
    assert math.isclose(sum(c * c for c in q), 1.0)
    back = frames.ned_euler_from_quaternion_enu_flu(*q)
    assert np.allclose(back, (phi, theta, psi), atol=1e-12)


def test_heading_and_yaw():
    assert math.isclose(frames.heading_to_yaw(0.0), math.pi / 2)            # north
    assert math.isclose(frames.heading_to_yaw(math.pi / 2), 0.0, abs_tol=1e-15)  # east
    assert math.isclose(frames.yaw_to_heading(frames.heading_to_yaw(2.5)), 2.5)
    assert frames.wrap_angle(3 * math.pi) == pytest.approx(-math.pi)


def test_nose_up_glider_points_up_in_enu():
    # theta > 0 (NED nose up): the body x axis in ENU has a positive z component.
    q = frames.quaternion_enu_flu_from_ned(0.0, 0.4, 0.0)
    r = frames.rotation_zyx(*frames.euler_from_quaternion(*q))
    assert r[2, 0] == pytest.approx(math.sin(0.4))


def test_odometry_round_trip_with_covariance():
    p, e, v, w = [10.0, -3.0, 25.0], [0.1, -0.3, 2.0], [0.4, 0.02, 0.05], [0.01, -0.02, 0.03]
    cov = np.diag([1.0, 4.0, 0.25])
    m = convert.odometry_msg(p, e, v, w, position_cov_ned=cov)
    assert m.pose.pose.position.z == -25.0
    assert m.pose.covariance[0] == 4.0   # ENU x is east: the NED east variance
    p2, e2, v2, w2 = convert.odometry_to_ned(m)
    assert np.allclose(p2, p) and np.allclose(e2, e) and np.allclose(v2, v) and np.allclose(w2, w)
    assert np.allclose(convert.odometry_position_cov_ned(m), cov)


def test_joint_state_by_name():
    m = convert.joint_state_msg('glider_actuators', [0.42, -0.5, 0.3])
    assert list(m.name) == ['mass_shifter', 'mass_roller', 'buoyancy_pump']
    m.name = list(reversed(m.name))
    m.position = list(reversed(m.position))
    assert np.allclose(convert.joint_state_values(m, 'glider_actuators'), [0.42, -0.5, 0.3])
    m.name = ['mass_shifter']
    with pytest.raises(ValueError, match='mass_roller'):
        convert.joint_state_values(m, 'glider_actuators')


def test_navsatfix_round_trip_and_no_fix():
    datum = Datum(59.9, 10.7)
    m = convert.navsatfix_msg([1500.0, -250.0, 0.0], datum, 3.0)
    assert np.allclose(convert.navsatfix_to_ned(m, datum), [1500.0, -250.0, 0.0], atol=1e-6)
    none = convert.navsatfix_msg(None, datum)
    assert convert.navsatfix_to_ned(none, datum) is None
    # no fake position at (0, 0): NaN coordinates (Foxglove's Map skips them), unknown covariance
    assert none.status.status == NavSatStatus.STATUS_NO_FIX
    assert all(math.isnan(v) for v in (none.latitude, none.longitude, none.altitude))
    assert none.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN
    # a message that claims a fix with a NaN coordinate gives no position either
    bad = convert.navsatfix_msg([1500.0, -250.0, 0.0], datum, 3.0)
    bad.longitude = math.nan
    assert convert.navsatfix_to_ned(bad, datum) is None


def test_position_fix_invalid_marker():
    assert convert.position_fix_to_ned(convert.position_fix_msg(None)) is None
    p, c = convert.position_fix_to_ned(convert.position_fix_msg([3.0, 4.0, 5.0], np.eye(3)))
    assert np.allclose(p, [3.0, 4.0, 5.0]) and np.allclose(c, np.eye(3))
