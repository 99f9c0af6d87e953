"""Absent samples on the lockstep sensor topics: how they are marked and recognised.

Lockstep topics are published every period, so a sensor that has no sample (an IMU gap, no
GPS fix, an acoustic dropout) still sends a message, marked invalid (see ``topics``):

- ``glider_imu``: zeros (orientation: the zero Euler angles), element 0 of all three
  covariances = -1 (the sensor_msgs/Imu convention for "no estimate"). Only all three mark a
  gap: a message with just ``orientation_covariance[0] = -1`` is a sample whose attitude
  covariance is not stated (``convert.imu_msg`` without ``euler_cov``) and is used;
- ``glider_gps`` / ``usv_gps``: status NO_FIX with NaN latitude/longitude/altitude (no
  position, not 0, 0: ``convert.navsatfix_msg``). NaN there is the mark, not a fault: only a
  message that claims a fix (status >= STATUS_FIX) with non-finite coordinates is corrupt
  (``navsatfix_corrupt``);
- ``usv_acoustic_fix`` / ``usv_acoustic_relative``: pose covariance[0] = -1.

The readers take light and rosidl messages alike (duck typing, no message import here).
"""
from __future__ import annotations

import math
from typing import Any


def imu_gap_msg() -> Any:
    """The message of an IMU sample that does not exist (light sensor_msgs/Imu)."""
    from .convert import imu_msg

    m = imu_msg([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    m.orientation_covariance[0] = -1.0
    m.angular_velocity_covariance[0] = -1.0
    m.linear_acceleration_covariance[0] = -1.0
    return m


def imu_parts_valid(msg: Any) -> tuple[bool, bool, bool]:
    """(orientation, angular rate, specific force) present in an Imu message."""
    return (msg.orientation_covariance[0] >= 0.0, msg.angular_velocity_covariance[0] >= 0.0,
            msg.linear_acceleration_covariance[0] >= 0.0)


def imu_valid(msg: Any) -> bool:
    """False for an IMU gap (element 0 of all three covariances -1), True otherwise."""
    return any(imu_parts_valid(msg))


def navsatfix_has_fix(msg: Any) -> bool:
    """True for a NavSatFix with a fix (status >= STATUS_FIX) and finite coordinates."""
    return (msg.status.status >= 0 and math.isfinite(msg.latitude)
            and math.isfinite(msg.longitude))


def navsatfix_corrupt(msg: Any) -> bool:
    """True for a NavSatFix that claims a fix (status >= STATUS_FIX) with a non-finite latitude,
    longitude or altitude; a NO_FIX message (NaN coordinates by convention) is not corrupt."""
    return msg.status.status >= 0 and not (math.isfinite(msg.latitude) and math.isfinite(msg.longitude)
                                           and math.isfinite(msg.altitude))
