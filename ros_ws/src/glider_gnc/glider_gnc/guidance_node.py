"""Guidance node: waypoint mission (Algorithm 3) with LOS/ILOS heading references.

Reads the navigation estimate (``glider_nav_odom``, never the simulator truth) and the GPS fix
status (``glider_gps``); publishes the autopilot references (``glider_reference``: ENU yaw,
glide pitch magnitude, depth band, surface request) and the navigation estimate in the path
frame (``glider_cross_track``) at 1 Hz, the active waypoints (latched ``glider_path``) and the
mission state transitions on ``/diagnostics``. A ``nav_msgs/Path`` on ``glider_set_path``
replaces the waypoints at the next guidance tick. The autopilot's abort to the surface
(``glider_autopilot_status``, read delayed: the one stamped before the tick) ends the mission:
state ABORTED (terminal), reported as ERROR, the surface requested from then on.

Waypoint convention (``path_origin``): ``first_waypoint`` (default; the mission config's
"the path runs from each waypoint to the next", the thesis' (x_k, y_k) -> (x_k+1, y_k+1)) - the
list is the whole path and the glider may start off it; a single waypoint makes a path from the
glider's first navigation estimate to it. ``start`` - the first leg always runs from the first
estimate (for a replaced path: the estimate when it arrives) to the first waypoint.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rcl_interfaces.msg import ParameterDescriptor, ParameterType
from sensor_msgs.msg import NavSatStatus

from glider_msgs_py import convert, qos, topics
from glider_msgs_py.frames import heading_to_yaw
from glider_msgs_py.runtime import run_node
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.stamps import NS_PER_S, set_stamp

from .guidance import LosParams, MissionParams, MissionState, WaypointGuidance
from .guidance.path import path_from_start, validate_waypoints

PATH_ORIGINS = ('start', 'first_waypoint')
_WARN_REASONS = ('no GPS fix',)


class GuidanceNode(LockstepNode):
    """Lockstep node 'guidance' (see glider_msgs_py.node_set)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(topics.GUIDANCE, **kwargs)
        self.los_params = LosParams(
            law=self._param('law', 'ilos'), lookahead_m=self._param('lookahead_m', 15.0),
            ki=self._param('ki', 0.05))
        self.mission_params = MissionParams(
            acceptance_radius_m=self._param('acceptance_radius_m', 50.0),
            pass_waypoint=self._param('pass_waypoint', True),
            depth_min_m=self._param('depth_min_m', 5.0),
            depth_max_m=self._param('depth_max_m', 60.0),
            pitch_abs_deg=self._param('pitch_abs_deg', 25.0),
            surface_depth_m=self._param('surface_depth_m', 1.0),
            fix_settle_s=self._param('fix_settle_s', 5.0),
            fix_timeout_s=self._param('fix_timeout_s', 900.0),
            max_submerged_s=self._param('max_submerged_s', 0.0),
            max_submerged_distance_m=self._param('max_submerged_distance_m', 0.0),
            first_dive_max_s=self._param('first_dive_max_s', 0.0),
            dive_growth=self._param('dive_growth', 1.0),
            start_with_fix=self._param('start_with_fix', True))
        self.path_origin = self._param('path_origin', 'first_waypoint')
        if self.path_origin not in PATH_ORIGINS:
            raise ValueError(f'parameter path_origin: {self.path_origin!r} is not one of '
                             f'{PATH_ORIGINS}')
        self.seed = self._param('seed', 1)
        north = self._array_param('waypoints_north_m', [0.0, 1500.0, 1500.0])
        east = self._array_param('waypoints_east_m', [0.0, 0.0, 1500.0])
        if len(north) != len(east):
            raise ValueError(f'parameters waypoints_north_m ({len(north)} values) and '
                             f'waypoints_east_m ({len(east)} values) must have the same length')
        self.waypoints = self._checked_waypoints(np.column_stack([north, east]),
                                                 'waypoints_north_m/waypoints_east_m')
        self.guidance: WaypointGuidance | None = None
        self._pending_path: np.ndarray | None = None
        self._last_nav: np.ndarray | None = None
        self._last_out = None

        self.add_input('glider_nav_odom')
        self.add_input('glider_gps')
        # the autopilot steps after the guidance within a tick: its status is read delayed
        self.add_input('glider_autopilot_status', delayed=True)
        self.add_output('glider_reference')
        self.add_output('glider_cross_track')
        self.add_step(self.rate_parameter('rate_hz', topics.TOPICS['glider_reference'].rate_hz),
                      self.step, inputs=['glider_nav_odom', 'glider_gps', 'glider_autopilot_status'],
                      outputs=['glider_reference', 'glider_cross_track'])
        self._path_pub = self.create_publisher(Path, topics.TOPICS['glider_path'].name,
                                               qos.profile(topics.TOPICS['glider_path'].qos))
        spec = topics.TOPICS['glider_set_path']
        self.create_subscription(Path, spec.name, self._on_set_path, qos.profile(spec.qos))
        if not self._prepends_start(self.waypoints):
            self._publish_path(self.waypoints)

    # --- parameters ---------------------------------------------------------------------
    def _param(self, name: str, default: Any) -> Any:
        return self.declare_parameter(name, default).value

    def _array_param(self, name: str, default: list[float]) -> np.ndarray:
        desc = ParameterDescriptor(type=ParameterType.PARAMETER_DOUBLE_ARRAY)
        value = self.declare_parameter(name, default, desc).value
        return np.asarray(list(value), dtype=float)

    def _prepends_start(self, waypoints: np.ndarray) -> bool:
        return self.path_origin == 'start' or len(waypoints) < 2

    @staticmethod
    def _checked_waypoints(wps: np.ndarray, source: str) -> np.ndarray:
        if wps.ndim != 2 or len(wps) < 1:
            raise ValueError(f'{source}: needs at least one waypoint, got none')
        if len(wps) >= 2:
            validate_waypoints(wps, source)
        elif not np.all(np.isfinite(wps)):
            raise ValueError(f'{source}: waypoints must be finite numbers')
        return wps

    # --- path topics ------------------------------------------------------------------------
    def _publish_path(self, path_ne: np.ndarray) -> None:
        msg = Path()
        msg.header.frame_id = topics.TOPICS['glider_path'].frame_id
        set_stamp(msg, self.sim_time_ns)
        for n, e in path_ne:
            pose = PoseStamped()
            pose.header = msg.header
            pose.pose.position.x, pose.pose.position.y = float(e), float(n)   # ENU
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        self._path_pub.publish(msg)

    def _on_set_path(self, msg: Path) -> None:
        frame = msg.header.frame_id
        if frame not in ('', topics.MAP):
            self.warn_input('glider_set_path', f'frame {frame!r} is not {topics.MAP!r}: ignored')
            return
        wps = np.array([[p.pose.position.y, p.pose.position.x] for p in msg.poses], dtype=float)
        try:
            self._pending_path = self._checked_waypoints(wps.reshape(-1, 2), 'glider_set_path')
        except ValueError as exc:
            self.warn_input('glider_set_path', f'{exc}: ignored')

    # --- the step -------------------------------------------------------------------------
    def step(self, t_ns: int, inputs: dict[str, Any]) -> dict[str, Any]:
        t_s = t_ns / NS_PER_S
        nav = self._navigation(inputs['glider_nav_odom'])
        fix = self._has_fix(inputs['glider_gps'])
        if self.guidance is None:
            self.guidance = WaypointGuidance(self.los_params, self.mission_params,
                                             self._full_path(self.waypoints, nav), n=1)
            if self._prepends_start(self.waypoints):
                self._publish_path(self.guidance.waypoints[0])
        if self._pending_path is not None:
            path = self._full_path(self._pending_path, nav)
            self._pending_path = None
            self.guidance.set_waypoints(path)
            self._publish_path(path)
            self._report(f'path replaced: {len(path)} points', {'event': 'set_path'})
        aborted = []
        if self._autopilot_aborted(inputs.get('glider_autopilot_status')):
            aborted = self.guidance.abort(t_s, np.array([True]), 'autopilot aborted to the surface '
                                          '(the reason is in its /diagnostics)')
        out = self.guidance.step(t_s, nav[None, :2], nav[None, 2], np.array([fix]))
        self._last_out = out
        for tr in aborted + out.transitions:
            level = DiagnosticStatus.WARN if tr.reason.startswith(_WARN_REASONS) else DiagnosticStatus.OK
            if tr.to_state == MissionState.ABORTED:
                level = DiagnosticStatus.ERROR
            self._report(f'{tr.from_state.name} -> {tr.to_state.name}: {tr.reason}',
                         {'event': 'transition', 'from': tr.from_state.name,
                          'to': tr.to_state.name, 'reason': tr.reason,
                          'target': str(tr.target), 't_s': f'{tr.t_s:.3f}'}, level)
        ref = convert.joint_state_msg('glider_reference', position=[
            heading_to_yaw(float(out.heading_ned[0])), float(out.pitch_abs_rad[0]),
            float(out.depth_min_m[0]), float(out.depth_max_m[0]), float(out.surface[0])])
        xt = convert.path_point_msg(float(out.along_m[0]), -float(out.cross_m[0]),
                                    int(out.target[0]))
        return {'glider_reference': ref, 'glider_cross_track': xt}

    def _full_path(self, waypoints: np.ndarray, nav: np.ndarray) -> np.ndarray:
        if not self._prepends_start(waypoints):
            return waypoints
        path = path_from_start(nav[None, :2], waypoints)[0]
        return validate_waypoints(path, 'start position + waypoints')

    def _navigation(self, msg) -> np.ndarray:
        """(north, east, depth) of the estimate; a non-finite one is replaced by the last."""
        if msg is not None:
            p = convert.ned_vec(msg.pose.pose.position)
            if np.all(np.isfinite(p)):
                self._last_nav = p
                return p
            self.warn_input('glider_nav_odom', f'non-finite position {p.tolist()}: last kept')
        if self._last_nav is None:
            raise RuntimeError('guidance: no finite navigation estimate yet on '
                               f'{topics.TOPICS["glider_nav_odom"].name}')
        return self._last_nav

    def _autopilot_aborted(self, msg) -> bool:
        """The autopilot's status says it aborted (None before its first message: no)."""
        if msg is None:
            return False
        try:
            (aborted,) = convert.joint_state_values(msg, 'glider_autopilot_status')
        except ValueError as exc:
            self.warn_input('glider_autopilot_status', f'{exc}: not read')
            return False
        if not math.isfinite(aborted):
            self.warn_input('glider_autopilot_status', f'aborted flag {aborted}: not read')
            return False
        return bool(aborted > 0.5)

    def _has_fix(self, msg) -> bool:
        if msg is None or msg.status.status < NavSatStatus.STATUS_FIX:
            return False
        if not (math.isfinite(msg.latitude) and math.isfinite(msg.longitude)
                and abs(msg.latitude) <= 90.0 and abs(msg.longitude) <= 180.0):
            self.warn_input('glider_gps', f'fix at ({msg.latitude}, {msg.longitude}) deg is not a '
                            'WGS84 position: no fix')
            return False
        return True

    # --- diagnostics ------------------------------------------------------------------------
    def _report(self, message: str, values: dict[str, str],
                level: int = DiagnosticStatus.OK) -> None:
        self.get_logger().info(f'{self.sim_time_ns / NS_PER_S:.1f} s: {message}')
        self.publish_diagnostics(level=level, message=message,
                                 values={**self.diagnostic_values(), **values})

    def diagnostic_values(self) -> dict[str, str]:
        if self.guidance is None:
            return {'state': 'not started'}
        m = self.guidance.mission
        values = {'state': MissionState(int(m.state[0])).name, 'target': str(int(m.target[0])),
                  'waypoints': str(m.n_waypoints), 'surfacings': str(int(m.surfacings[0])),
                  'law': self.los_params.law, 'sigma': f'{self.guidance.los.sigma[0]:.3f}'}
        if self._last_out is not None:
            values['along_track_m'] = f'{self._last_out.along_m[0]:.2f}'
            values['cross_track_m'] = f'{self._last_out.cross_m[0]:.2f}'
        return values


def main(args: list[str] | None = None) -> int:
    """Run the guidance node alone (its own process)."""
    return run_node(GuidanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
