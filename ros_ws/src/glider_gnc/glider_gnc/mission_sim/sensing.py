"""The glider sensor nodes of the graph for a batch: IMU/AHRS, pressure, GPS (glider_sim models).

Gliders are grouped by noise_scale; each group has one model of each sensor whose row i draws
from glider i's ``node_rng(seed, <sensor node name>)``, as that glider's sensor node does
(``RowStreams``). Every glider therefore sees exactly the noise of the node graph run with its
seed, whichever other gliders share its batch (gliders with the same seed see the same noise).

The navigation and the autopilot read the same numbers the messages carry: the AHRS attitude
(sampled from the truth attitude and passed on, each through the ENU/FLU quaternion of the
Odometry and Imu messages), gyro rates and specific force (10 Hz), the depth converted back
from the transducer's pressure (held between its 2 Hz samples), the GPS fix (1 Hz, status held
in between; its position passed through WGS84 around the glider's datum and back, as the
NavSatFix does) and the plant's actuator state.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from glider_msgs_py import topics
from glider_msgs_py.frames import ned_euler_from_quaternion_enu_flu, quaternion_enu_flu_from_ned
from glider_msgs_py.geodesy import Datum, geodetic_to_ned, ned_to_geodetic
from glider_msgs_py.seawater import depth_from_pressure
from glider_msgs_py.seeding import node_rng
from glider_sim.seawing import SeawingParams
from glider_sim.sensors.gps import Gps, GpsParams
from glider_sim.sensors.imu import Imu, ImuParams
from glider_sim.sensors.noise import RowStreams
from glider_sim.sensors.pressure import PressureParams, PressureSensor

from .scenario import GliderScenario
from .schedule import Schedule


def through_quaternion(euler: np.ndarray) -> np.ndarray:
    """Euler angles (N, 3) rad as a node reads them from an Odometry/Imu orientation: NED Euler
    -> ENU/FLU quaternion -> NED Euler, with the converters' scalar maths (the last-bit rounding
    of the round trip, which the closed loop would otherwise amplify into a different run)."""
    return np.array([ned_euler_from_quaternion_enu_flu(*quaternion_enu_flu_from_ned(*row))
                     for row in euler.tolist()]).reshape(-1, 3)


def seed_streams(seeds: Sequence[int], node: str) -> RowStreams:
    """The streams of sensor node ``node`` for gliders with ``seeds``: ``node_rng(seed, node)``
    per glider, one generator for gliders that share a seed."""
    gens = {s: node_rng(s, node) for s in dict.fromkeys(seeds)}
    return RowStreams([gens[s] for s in seeds])


@dataclass
class Measurements:
    """What the navigation and the autopilot read at one tick (N gliders, NED/FRD).

    euler (N, 3) rad, omega (N, 3) rad/s, force (N, 3) m/s^2: the IMU sample of the tick;
    depth (N,) m: from the latest pressure sample; actuators (N, 3): r_x m, gamma rad, m_b kg;
    gps_fix (N,): the latest GPS message has a fix; gps_new_ne (N, 2) m: the fix published at
    this tick (NaN rows: none), or None on ticks without a GPS sample. eta (N, 6): the true
    position and Euler angles the sensors sampled (the truth, for the truth navigation only).
    """

    euler: np.ndarray
    omega: np.ndarray
    force: np.ndarray
    depth: np.ndarray
    actuators: np.ndarray
    gps_fix: np.ndarray
    gps_new_ne: np.ndarray | None
    eta: np.ndarray


class SensorSuite:
    """IMU, pressure and GPS models of N gliders on the schedule's rates."""

    def __init__(self, scenarios: Sequence[GliderScenario], schedule: Schedule,
                 vehicle: SeawingParams | None = None) -> None:
        self.n = n = len(scenarios)
        self.schedule = schedule
        self.vehicle = vehicle if vehicle is not None else SeawingParams()
        self.groups: list[tuple[np.ndarray, Imu, PressureSensor, Gps]] = []
        scales: dict[float, list[int]] = {}
        for i, s in enumerate(scenarios):
            scales.setdefault(float(s.noise_scale), []).append(i)
        for scale, idx in scales.items():
            m = len(idx)
            seeds = [scenarios[i].seed for i in idx]
            self.groups.append((
                np.array(idx),
                Imu(m, schedule.imu_hz, ImuParams().scaled(scale), seed_streams(seeds, topics.IMU)),
                PressureSensor(m, PressureParams().scaled(scale),
                               seed_streams(seeds, topics.PRESSURE)),
                Gps(m, schedule.gps_hz, GpsParams().scaled(scale),
                    seed_streams(seeds, topics.GPS))))
        datums: dict[Datum, list[int]] = {}
        for i, s in enumerate(scenarios):
            datums.setdefault(Datum(*s.datum_deg), []).append(i)
        self.datums = [(d, np.array(idx)) for d, idx in datums.items()]
        self.depth = np.zeros(n)
        self.gps_fix = np.zeros(n, dtype=bool)
        self._pressure_ticks = schedule.ticks(schedule.pressure_hz)
        self._gps_ticks = schedule.ticks(schedule.gps_hz)

    def measure(self, k: int, t: float, plant) -> Measurements:
        """Sample the sensors due at tick k (time t) from the plant's state at t."""
        eta = plant.eta
        accel = plant.accel_body
        omega = plant.nu_r[:, 3:6]
        euler = np.empty((self.n, 3))
        gyro = np.empty((self.n, 3))
        force = np.empty((self.n, 3))
        pressure_due = k % self._pressure_ticks == 0
        gps_due = k % self._gps_ticks == 0
        gps_new = np.full((self.n, 2), np.nan) if gps_due else None
        gps_down = np.zeros(self.n)
        attitude = through_quaternion(eta[:, 3:6])      # the sensor nodes read the truth odometry
        if gps_due:
            up = np.atleast_1d(self.vehicle.at_surface(eta[:, 2], attitude[:, 1]))
        for idx, imu, pressure, gps in self.groups:
            s = imu.measure(accel[idx], omega[idx], attitude[idx])
            euler[idx], gyro[idx], force[idx] = through_quaternion(s.euler), s.angular_rate, \
                s.specific_force
            if pressure_due:
                self.depth[idx] = depth_from_pressure(pressure.measure(eta[idx, 2]))
            if gps_due:
                fix, meas = gps.measure(eta[idx, :3], up[idx])
                self.gps_fix[idx] = fix
                gps_new[idx] = np.where(fix[:, None], meas[:, :2], np.nan)
                gps_down[idx] = meas[:, 2]
        if gps_due:
            gps_new = self._through_wgs84(gps_new, gps_down)
        return Measurements(euler, gyro, force, self.depth.copy(), plant.actuators,
                            self.gps_fix.copy(), gps_new, eta)

    def _through_wgs84(self, gps_ne: np.ndarray, down: np.ndarray) -> np.ndarray:
        """The fixes (N, 2) m as the navigation reads them from NavSatFix: NED -> WGS84 lat/lon/alt
        (float64) -> NED around each glider's datum (the sub-nanometre rounding of the round trip
        is what keeps the batch estimate bit-equal to the node's)."""
        out = gps_ne.copy()
        for datum, idx in self.datums:
            rows = idx[np.all(np.isfinite(gps_ne[idx]), axis=1)]
            if rows.size:
                ned = np.column_stack([gps_ne[rows], down[rows]])
                out[rows] = geodetic_to_ned(*ned_to_geodetic(ned, datum), datum)[:, :2]
        return out
