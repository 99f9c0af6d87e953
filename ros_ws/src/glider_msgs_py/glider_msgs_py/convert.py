"""Converters between the core's NED/FRD numbers and the standard messages (ENU/FLU).

The core hands over and receives plain numbers in the maths frames (world NED, body FRD,
zyx Euler (phi, theta, psi) with psi the compass heading); the messages carry REP-103 frames.
Stamps and default frame ids are set by ``LockstepNode``; these functions fill in the payload.
Covariances: 3x3 blocks rotate with the frame change (C' = T C T^T); an unknown covariance is
marked with -1 in element 0 (sensor_msgs convention).

The ``*_msg`` builders return light messages (``light_msgs``: same fields as the rosidl classes,
lists for arrays, no per-field checks; the lockstep encoder checks them). The readers take light
and rosidl messages alike.
"""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .light_msgs import light_class
from .frames import ned_euler_from_quaternion_enu_flu, quaternion_enu_flu_from_ned
from .geodesy import Datum, geodetic_to_ned, ned_to_geodetic
from .topics import joint_names

AccelStamped = light_class('geometry_msgs/msg/AccelStamped')
PointStamped = light_class('geometry_msgs/msg/PointStamped')
PoseWithCovarianceStamped = light_class('geometry_msgs/msg/PoseWithCovarianceStamped')
TwistWithCovarianceStamped = light_class('geometry_msgs/msg/TwistWithCovarianceStamped')
Vector3Stamped = light_class('geometry_msgs/msg/Vector3Stamped')
Odometry = light_class('nav_msgs/msg/Odometry')
FluidPressure = light_class('sensor_msgs/msg/FluidPressure')
Imu = light_class('sensor_msgs/msg/Imu')
JointState = light_class('sensor_msgs/msg/JointState')
NavSatFix = light_class('sensor_msgs/msg/NavSatFix')
NavSatStatus = light_class('sensor_msgs/msg/NavSatStatus')


# The frame changes are signed permutations (frames.NED_TO_ENU, FRD_TO_FLU): C' = T C T^T is
# C'_ij = s_i s_j C_p(i)p(j). Done on Python floats: the same values as the matrix products
# (+ 0.0 keeps zeros unsigned), a fraction of the cost of numpy on 3x3.
_ENU = ((1, 0, 2), (1.0, 1.0, -1.0))
_FLU = ((0, 1, 2), (1.0, -1.0, -1.0))


def _frame_cov(c, change) -> list[list[float]]:
    """3x3 covariance (any 9-element layout) in the other frame, as nested lists."""
    r = np.asarray(c, dtype=float).reshape(3, 3).tolist()
    (p0, p1, p2), (s0, s1, s2) = change
    a, b, d = r[p0], r[p1], r[p2]
    return [[a[p0] + 0.0, s0 * s1 * a[p1] + 0.0, s0 * s2 * a[p2] + 0.0],
            [s1 * s0 * b[p0] + 0.0, b[p1] + 0.0, s1 * s2 * b[p2] + 0.0],
            [s2 * s0 * d[p0] + 0.0, s2 * s1 * d[p1] + 0.0, d[p2] + 0.0]]


def cov3_ned_to_enu(c: np.ndarray) -> np.ndarray:
    """3x3 covariance of a world vector NED -> ENU (and back)."""
    return np.array(_frame_cov(c, _ENU))


def cov3_frd_to_flu(c: np.ndarray) -> np.ndarray:
    """3x3 covariance of a body vector FRD -> FLU (and back)."""
    return np.array(_frame_cov(c, _FLU))


def _cov6(pos: list[list[float]] | None, rot: list[list[float]] | None) -> list[float]:
    """Row-major 6x6 covariance with the 3x3 blocks pos (upper left) and rot (lower right)."""
    z3 = [0.0, 0.0, 0.0]
    p = pos or (z3, z3, z3)
    r = rot or (z3, z3, z3)
    return (p[0] + z3 + p[1] + z3 + p[2] + z3 + z3 + r[0] + z3 + r[1] + z3 + r[2])


def _flat9(rows: list[list[float]]) -> list[float]:
    return rows[0] + rows[1] + rows[2]


def _block3(cov: Sequence[float]) -> list[list[float]]:
    """Upper-left 3x3 block of a row-major 6x6 covariance."""
    return [[cov[0], cov[1], cov[2]], [cov[6], cov[7], cov[8]], [cov[12], cov[13], cov[14]]]


def _v3(vec, values) -> None:
    vec.x, vec.y, vec.z = float(values[0]), float(values[1]), float(values[2])


def _a3(vec) -> np.ndarray:
    return np.array([vec.x, vec.y, vec.z])


def ned_vec(vec) -> np.ndarray:
    """A world ENU geometry_msgs Vector3/Point as a NED array."""
    return np.array([vec.y, vec.x, -vec.z])


def frd_vec(vec) -> np.ndarray:
    """A body FLU geometry_msgs Vector3 as an FRD array."""
    return np.array([vec.x, -vec.y, -vec.z])


def _set_ned(vec, v_ned) -> None:
    vec.x, vec.y, vec.z = float(v_ned[1]), float(v_ned[0]), -float(v_ned[2])


def _set_frd(vec, v_frd) -> None:
    vec.x, vec.y, vec.z = float(v_frd[0]), -float(v_frd[1]), -float(v_frd[2])


def _set_quat(q, euler_ned) -> None:
    q.x, q.y, q.z, q.w = quaternion_enu_flu_from_ned(*map(float, euler_ned))


def _euler(q) -> np.ndarray:
    return np.array(ned_euler_from_quaternion_enu_flu(q.x, q.y, q.z, q.w))


# --- Odometry -----------------------------------------------------------------------------
def odometry_msg(position_ned: Sequence[float], euler_ned: Sequence[float],
                 velocity_frd: Sequence[float], omega_frd: Sequence[float],
                 position_cov_ned: np.ndarray | None = None,
                 euler_cov: np.ndarray | None = None,
                 velocity_cov_frd: np.ndarray | None = None) -> Odometry:
    """Odometry (pose in map ENU, twist in the body FLU child frame) from NED/FRD numbers."""
    m = Odometry()
    _set_ned(m.pose.pose.position, position_ned)
    _set_quat(m.pose.pose.orientation, euler_ned)
    _set_frd(m.twist.twist.linear, velocity_frd)
    _set_frd(m.twist.twist.angular, omega_frd)
    if position_cov_ned is not None or euler_cov is not None:
        m.pose.covariance = _cov6(None if position_cov_ned is None else _frame_cov(position_cov_ned, _ENU),
                                  None if euler_cov is None else _frame_cov(euler_cov, _FLU))
    if velocity_cov_frd is not None:
        m.twist.covariance = _cov6(_frame_cov(velocity_cov_frd, _FLU), None)
    return m


def odometry_to_ned(m: Odometry) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(position NED, Euler (phi, theta, psi), velocity FRD, angular rate FRD) of an Odometry."""
    return (ned_vec(m.pose.pose.position), _euler(m.pose.pose.orientation),
            frd_vec(m.twist.twist.linear), frd_vec(m.twist.twist.angular))


def odometry_position_cov_ned(m: Odometry) -> np.ndarray:
    """3x3 position covariance (NED) of an Odometry."""
    return np.array(_frame_cov(_block3(m.pose.covariance), _ENU))


# --- Imu ----------------------------------------------------------------------------------
def imu_msg(euler_ned: Sequence[float], omega_frd: Sequence[float], specific_force_frd: Sequence[float],
            euler_cov: np.ndarray | None = None, omega_cov: np.ndarray | None = None,
            force_cov: np.ndarray | None = None) -> Imu:
    """Imu (orientation ENU/FLU, angular rate and specific force FLU) from NED/FRD numbers."""
    m = Imu()
    _set_quat(m.orientation, euler_ned)
    _set_frd(m.angular_velocity, omega_frd)
    _set_frd(m.linear_acceleration, specific_force_frd)
    if euler_cov is None:
        m.orientation_covariance[0] = -1.0
    else:
        m.orientation_covariance = _flat9(_frame_cov(euler_cov, _FLU))
    if omega_cov is not None:
        m.angular_velocity_covariance = _flat9(_frame_cov(omega_cov, _FLU))
    if force_cov is not None:
        m.linear_acceleration_covariance = _flat9(_frame_cov(force_cov, _FLU))
    return m


def imu_to_ned(m: Imu) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Euler (phi, theta, psi), angular rate FRD, specific force FRD) of an Imu."""
    return _euler(m.orientation), frd_vec(m.angular_velocity), frd_vec(m.linear_acceleration)


# --- FluidPressure ------------------------------------------------------------------------
def fluid_pressure_msg(pressure_pa: float, variance_pa2: float = 0.0) -> FluidPressure:
    """FluidPressure (absolute, Pa)."""
    return FluidPressure(fluid_pressure=float(pressure_pa), variance=float(variance_pa2))


# --- NavSatFix ----------------------------------------------------------------------------
def navsatfix_msg(position_ned: Sequence[float] | None, datum: Datum,
                  horizontal_std_m: float = 0.0, vertical_std_m: float = 0.0) -> NavSatFix:
    """NavSatFix of a local NED position around ``datum``. None (no fix): status NO_FIX, NaN
    latitude/longitude/altitude and COVARIANCE_TYPE_UNKNOWN, as GNSS drivers publish it (and the
    Foxglove Map panel skips a NavSatFix with non-finite coordinates), not a position at 0, 0."""
    m = NavSatFix()
    m.status.service = NavSatStatus.SERVICE_GPS
    if position_ned is None:
        m.status.status = NavSatStatus.STATUS_NO_FIX
        m.latitude = m.longitude = m.altitude = math.nan
        m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
        return m
    lat, lon, alt = ned_to_geodetic(np.asarray(position_ned, dtype=float), datum)
    m.status.status = NavSatStatus.STATUS_FIX
    m.latitude, m.longitude, m.altitude = float(lat), float(lon), float(alt)
    h, v = horizontal_std_m ** 2, vertical_std_m ** 2
    m.position_covariance = [h, 0.0, 0.0, 0.0, h, 0.0, 0.0, 0.0, v]  # ENU
    m.position_covariance_type = NavSatFix.COVARIANCE_TYPE_DIAGONAL_KNOWN
    return m


def navsatfix_to_ned(m: NavSatFix, datum: Datum) -> np.ndarray | None:
    """Local NED position (m) of a fix around ``datum``; None without a fix."""
    if m.status.status < NavSatStatus.STATUS_FIX:
        return None
    if not all(math.isfinite(v) for v in (m.latitude, m.longitude, m.altitude)):
        return None
    return geodetic_to_ned(m.latitude, m.longitude, m.altitude, datum)


# --- JointState ---------------------------------------------------------------------------
def joint_state_msg(group: str, position: Sequence[float] | None = None,
                    velocity: Sequence[float] | None = None,
                    effort: Sequence[float] | None = None) -> JointState:
    """JointState with the registry's entry names of ``group`` (topic key or JOINT_NAMES key)."""
    names = joint_names(group)
    m = JointState()
    m.name = names
    for field, values in (('position', position), ('velocity', velocity), ('effort', effort)):
        if values is not None:
            values = [float(v) for v in values]
            if len(values) != len(names):
                raise ValueError(f'{group}.{field}: {len(values)} values for {len(names)} names')
            setattr(m, field, values)
    return m


def joint_state_values(m: JointState, group: str, field: str = 'position') -> np.ndarray:
    """Values of ``field`` in the registry's order of ``group`` (reorders by name).

    Raises ValueError naming the missing entry if the message lacks one.
    """
    names = joint_names(group)
    values = getattr(m, field)
    if list(m.name) == names and len(values) == len(names):
        return np.asarray(values, dtype=float)
    index = {n: i for i, n in enumerate(m.name)}
    out = np.empty(len(names))
    for j, n in enumerate(names):
        i = index.get(n)
        if i is None or i >= len(values):
            raise ValueError(f'{group}: JointState has no {field} for {n!r}')
        out[j] = values[i]
    return out


# --- small geometry messages ----------------------------------------------------------------
def vector3_msg_ned(v_ned: Sequence[float]) -> Vector3Stamped:
    """Vector3Stamped in map ENU from a NED vector (currents)."""
    m = Vector3Stamped()
    _set_ned(m.vector, v_ned)
    return m


def vector3_to_ned(m: Vector3Stamped) -> np.ndarray:
    """NED array of a map-frame Vector3Stamped."""
    return ned_vec(m.vector)


def accel_msg(accel_frd: Sequence[float], angular_accel_frd: Sequence[float]) -> AccelStamped:
    """AccelStamped in the body FLU frame from FRD accelerations."""
    m = AccelStamped()
    _set_frd(m.accel.linear, accel_frd)
    _set_frd(m.accel.angular, angular_accel_frd)
    return m


def accel_to_frd(m: AccelStamped) -> tuple[np.ndarray, np.ndarray]:
    """(linear, angular) accelerations FRD of a body-frame AccelStamped."""
    return frd_vec(m.accel.linear), frd_vec(m.accel.angular)


def twist_cov_msg(velocity_frd: Sequence[float], velocity_cov_frd: np.ndarray | None = None) -> TwistWithCovarianceStamped:
    """TwistWithCovarianceStamped (body FLU linear velocity) from FRD numbers."""
    m = TwistWithCovarianceStamped()
    _set_frd(m.twist.twist.linear, velocity_frd)
    if velocity_cov_frd is not None:
        m.twist.covariance = _cov6(_frame_cov(velocity_cov_frd, _FLU), None)
    return m


def twist_cov_to_frd(m: TwistWithCovarianceStamped) -> tuple[np.ndarray, np.ndarray]:
    """(velocity FRD, 3x3 covariance FRD) of a body-frame TwistWithCovarianceStamped."""
    return frd_vec(m.twist.twist.linear), np.array(_frame_cov(_block3(m.twist.covariance), _FLU))


def position_fix_msg(position: Sequence[float] | None, cov3: np.ndarray | None = None,
                     *, body: bool = False) -> PoseWithCovarianceStamped:
    """PoseWithCovarianceStamped position fix (world NED or, with body=True, FRD numbers).

    None -> no fix: covariance[0] = -1 and a zero position (the lockstep message is still sent).
    """
    m = PoseWithCovarianceStamped()
    m.pose.pose.orientation.w = 1.0
    if position is None:
        c = [0.0] * 36
        c[0] = -1.0
        m.pose.covariance = c
        return m
    if body:
        _set_frd(m.pose.pose.position, position)
        c3 = None if cov3 is None else _frame_cov(cov3, _FLU)
    else:
        _set_ned(m.pose.pose.position, position)
        c3 = None if cov3 is None else _frame_cov(cov3, _ENU)
    m.pose.covariance = _cov6(c3, None)
    return m


def position_fix_to_ned(m: PoseWithCovarianceStamped, *, body: bool = False) -> tuple[np.ndarray, np.ndarray] | None:
    """(position, 3x3 covariance) in NED (or FRD with body=True); None for a no-fix message."""
    if m.pose.covariance[0] < 0.0:
        return None
    c = _block3(m.pose.covariance)
    if body:
        return frd_vec(m.pose.pose.position), np.array(_frame_cov(c, _FLU))
    return ned_vec(m.pose.pose.position), np.array(_frame_cov(c, _ENU))


def path_point_msg(along_m: float, cross_left_m: float, index: int) -> PointStamped:
    """PointStamped in the path frame: x along-track, y cross-track to the left, z leg index."""
    m = PointStamped()
    m.point.x, m.point.y, m.point.z = float(along_m), float(cross_left_m), float(index)
    return m


def finite(*values: float) -> bool:
    """True if every value is a finite number."""
    return all(math.isfinite(float(v)) for v in values)
