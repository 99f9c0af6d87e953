"""Batch closed-loop mission simulator: N gliders flown together on the node graph's schedule.

Per lockstep tick t = k * tick_s, in the graph's data-flow order and with the same core objects
the nodes call:

1. plant (glider_sim.GliderBatch, 10 Hz): integrates [t - tick, t] with the autopilot command
   stamped < t (the delayed input that closes the loop);
2. sensors (glider_sim sensor models): IMU every tick, pressure and GPS at their rates;
3. navigation (glider_gnc.navigation.DeadReckoning, at the IMU rate; or the truth), publishing
   its estimate at 2 Hz;
4. guidance (glider_gnc.guidance.WaypointGuidance, 1 Hz) on the estimate and the GPS status;
5. autopilot (glider_gnc.control.Autopilot, 2 Hz) on the references, the IMU attitude, the
   pressure depth and the actuator state.

Gliders that share parameters share one core object (a group); each glider sees the random
streams of its scenario's seed (``glider_msgs_py.seeding``; row i of the batch sensors draws
from glider i's generators, ``sensing.SensorSuite``), so glider i of a batch flies as the node
graph does with that seed, whichever gliders share its batch.
"""
from __future__ import annotations

import math
import time
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from glider_msgs_py.frames import heading_to_yaw, yaw_to_heading
from glider_msgs_py.seeding import node_rng
from glider_msgs_py.stamps import NS_PER_S
from glider_sim.currents import RNG_STREAM, CurrentModel, current_from_config
from glider_sim.plant import GliderBatch
from glider_sim.seawing import SeawingParams

from ..control import Autopilot, AutopilotParams, default_autopilot_params
from ..guidance.path import track_errors
from ..guidance.mission import MissionState
from ..guidance.waypoint_guidance import WaypointGuidance
from ..navigation import DeadReckoning, DeadReckoningParams, default_model_path, load_model
from ..navigation.dead_reckoning import default_params
from .log import LogBuilder, MissionLog
from .scenario import GliderScenario
from .schedule import Schedule
from .sensing import SensorSuite


def groups(keys: Sequence[Hashable]) -> list[tuple[Hashable, np.ndarray]]:
    """[(key, indices)] of equal keys, in order of first appearance."""
    out: dict[Hashable, list[int]] = {}
    for i, k in enumerate(keys):
        out.setdefault(k, []).append(i)
    return [(k, np.array(v, dtype=int)) for k, v in out.items()]


class PerGliderCurrent(CurrentModel):
    """One current model per glider of a batch (glider i sees models[i])."""

    def __init__(self, models: Sequence[CurrentModel]) -> None:
        self.models = list(models)

    def velocity_ned(self, t: float, pos_ned: np.ndarray) -> np.ndarray:
        pos = np.asarray(pos_ned, dtype=float)
        return np.concatenate([m.velocity_ned(t, pos[i:i + 1]) for i, m in enumerate(self.models)])


def build_current(scenarios: Sequence[GliderScenario]) -> CurrentModel:
    """The batch current: one vectorised constant current when all are constant, else a
    per-glider stack of ``current_from_config`` models (random ones seeded as the plant node)."""
    cfgs = [dict(s.current) for s in scenarios]
    kinds = {str(c.get('type', 'constant' if c else 'none')) for c in cfgs}
    if kinds <= {'constant', 'none'} and all(set(c) <= {'type', 'speed_mps', 'direction_deg'}
                                             for c in cfgs):
        speed = np.array([0.0 if c.get('type') == 'none' else float(c.get('speed_mps', 0.0))
                          for c in cfgs])
        direction = np.array([float(c.get('direction_deg', 0.0)) for c in cfgs])
        return current_from_config({'type': 'constant', 'speed_mps': speed,
                                    'direction_deg': direction})
    return PerGliderCurrent([current_from_config(c, rng=node_rng(s.seed, RNG_STREAM))
                             for c, s in zip(cfgs, scenarios)])


def navigation_params(method: str, model, schedule: Schedule,
                      current_model: str = 'auto') -> DeadReckoningParams:
    """The dead-reckoning parameters the navigation node uses by default (the same function),
    with the mission's current model."""
    p = default_params(method, model, 1.0 / schedule.imu_hz)
    return replace(p, current=replace(p.current, model=current_model))


@dataclass
class _NavGroup:
    method: str
    idx: np.ndarray
    core: DeadReckoning | None          # None: truth


class MissionSimulator:
    """Fly ``scenarios`` (one glider each) together; ``run`` returns a MissionLog."""

    def __init__(self, scenarios: Sequence[GliderScenario], *, schedule: Schedule = Schedule(),
                 autopilot_params: AutopilotParams | None = None,
                 plant_params: SeawingParams | None = None,
                 record_period_s: float = 1.0) -> None:
        self.scenarios = list(scenarios)
        if not self.scenarios:
            raise ValueError('MissionSimulator needs at least one glider scenario')
        self.n = n = len(self.scenarios)
        self.schedule = schedule
        self.record_ticks = schedule.ticks(1.0 / record_period_s)
        eta0 = np.array([[s.start_ne_m[0], s.start_ne_m[1], s.start_depth_m, 0.0, 0.0,
                          math.radians(s.start_heading_deg)] for s in self.scenarios])
        self.plant = GliderBatch(n, plant_params, dt=schedule.tick_s,
                                 current=build_current(self.scenarios), eta0=eta0)
        self.sensors = SensorSuite(self.scenarios, schedule)
        self.navigation = self._navigation_groups()
        self.guidance = []
        for (los, mission, m), idx in groups([(s.los, s.mission, len(s.path()))
                                              for s in self.scenarios]):
            paths = np.stack([self.scenarios[i].path() for i in idx])
            self.guidance.append((idx, WaypointGuidance(los, mission, paths, len(idx))))
        self.autopilots = []
        for preset, idx in groups([s.gains_preset for s in self.scenarios]):
            params = autopilot_params or default_autopilot_params(
                preset, dt_s=1.0 / schedule.autopilot_hz)
            self.autopilots.append((idx, Autopilot(params, len(idx))))
        # the latest output of each stage (what its consumers read as "stamp <= t")
        self.nav_ne = eta0[:, :2].copy()
        self.nav_depth = eta0[:, 2].copy()
        self.reference = None
        self.command: np.ndarray | None = None
        self.cross_nav = np.zeros(n)
        self.events = []
        self.fixes = []

    def _navigation_groups(self) -> list[_NavGroup]:
        out = []
        for (method, model_path, current_model), idx in groups(
                [(s.navigation, s.model_path, s.current_model) for s in self.scenarios]):
            if method == 'truth':
                out.append(_NavGroup(method, idx, None))
                continue
            model = None
            if method == 'rnn':
                model = load_model(model_path or default_model_path())
            start = np.array([self.scenarios[i].start_ne_m for i in idx], dtype=float)
            core = DeadReckoning(len(idx), navigation_params(method, model, self.schedule,
                                                             current_model),
                                 model, start, np.zeros((len(idx), 2)))
            out.append(_NavGroup(method, idx, core))
        return out

    # --- one tick -----------------------------------------------------------------------
    def _step_navigation(self, k: int, t: float, meas) -> None:
        sch = self.schedule
        publish = k % sch.ticks(sch.nav_hz) == 0
        eta = meas.eta
        for g in self.navigation:
            i = g.idx
            if g.core is None:
                if publish:
                    self.nav_ne[i] = eta[i, :2]
                    self.nav_depth[i] = eta[i, 2]
                continue
            gps = meas.gps_new_ne[i] if meas.gps_new_ne is not None else None
            true_rel = self.plant.nu_r[i, :3] if g.method == 'oracle' else None
            g.core.step(t, meas.euler[i], meas.omega[i], meas.force[i], meas.depth[i],
                        meas.actuators[i], gps, true_rel)
            ev = g.core.events
            for j in np.flatnonzero(ev.mask):
                err = ev.error_ne[j]
                self.fixes.append({'t_s': t, 'glider': int(i[j]), 'error_north_m': float(err[0]),
                                   'error_east_m': float(err[1]),
                                   'error_m': float(np.hypot(*err)),
                                   'submerged_s': float(ev.interval_s[j])})
            if publish:
                self.nav_ne[i] = g.core.position_ne
                self.nav_depth[i] = g.core.depth

    def _step_guidance(self, t: float, gps_fix: np.ndarray) -> None:
        n = self.n
        ref = {'heading': np.zeros(n), 'pitch_abs': np.zeros(n), 'depth_min': np.zeros(n),
               'depth_max': np.zeros(n), 'surface': np.zeros(n, dtype=bool),
               'state': np.zeros(n, dtype=int), 'target': np.zeros(n, dtype=int)}
        for idx, g in self.guidance:
            out = g.step(t, self.nav_ne[idx], self.nav_depth[idx], gps_fix[idx])
            # the autopilot reads the heading as the reference message carries it (ENU yaw)
            ref['heading'][idx] = yaw_to_heading(heading_to_yaw(out.heading_ned))
            ref['pitch_abs'][idx] = out.pitch_abs_rad
            ref['depth_min'][idx] = out.depth_min_m
            ref['depth_max'][idx] = out.depth_max_m
            ref['surface'][idx] = out.surface
            ref['state'][idx] = out.state
            ref['target'][idx] = out.target
            self.cross_nav[idx] = out.cross_m
            self.events += [replace(tr, vehicle=int(idx[tr.vehicle])) for tr in out.transitions]
        self.reference = ref

    def _step_autopilot(self, t: float, meas) -> None:
        ref = self.reference
        cmd = np.zeros((self.n, 3)) if self.command is None else self.command.copy()
        for idx, ap in self.autopilots:
            cmd[idx] = ap.step(t, ref['heading'][idx], ref['pitch_abs'][idx],
                               ref['depth_min'][idx], ref['depth_max'][idx], ref['surface'][idx],
                               meas.euler[idx], meas.omega[idx], meas.depth[idx],
                               meas.actuators[idx])
        self.command = cmd

    def _vbs_phase(self) -> np.ndarray:
        phase = np.zeros(self.n, dtype=int)
        for idx, ap in self.autopilots:
            phase[idx] = ap.vbs.phase
        return phase

    def _true_track(self) -> tuple[np.ndarray, np.ndarray]:
        along, cross = np.zeros(self.n), np.zeros(self.n)
        pos = self.plant.eta[:, :2]
        for idx, g in self.guidance:
            p_from, _, xi = g.mission.leg()
            along[idx], cross[idx] = track_errors(pos[idx], p_from, xi)
        return along, cross

    # --- the run ------------------------------------------------------------------------
    def run(self, duration_s: float, *, stop_when_done: bool = True,
            progress: Callable[[float, float], None] | None = None) -> MissionLog:
        """Fly until duration_s (s) or until every glider is DONE; returns the log."""
        sch = self.schedule
        steps = int(round(duration_s / sch.tick_s))
        every = {name: sch.ticks(getattr(sch, name)) for name in
                 ('guidance_hz', 'autopilot_hz')}
        log = LogBuilder()
        wall0 = time.perf_counter()
        for k in range(steps + 1):
            t = k * sch.tick_ns / NS_PER_S      # the sim time the nodes see (ns stamps)
            if k > 0:
                self.plant.step(self.command)
            meas = self.sensors.measure(k, t, self.plant)
            self._step_navigation(k, t, meas)
            if k % every['guidance_hz'] == 0:
                self._step_guidance(t, meas.gps_fix)
            if k % every['autopilot_hz'] == 0:
                self._step_autopilot(t, meas)
            if k % self.record_ticks == 0:
                self._record(log, t)
                if progress is not None:
                    progress(t, duration_s)
                if stop_when_done and np.all(self.reference['state'] == int(MissionState.DONE)):
                    break
        paths = [None] * self.n
        for idx, g in self.guidance:
            for j, i in enumerate(idx):
                paths[i] = g.waypoints[j].copy()
        return log.build(events=sorted(self.events, key=lambda e: e.t_s), fixes=self.fixes,
                         paths=paths, wall_s=time.perf_counter() - wall0)

    def _record(self, log: LogBuilder, t: float) -> None:
        eta = self.plant.eta
        along, cross = self._true_track()
        cur = self.plant.current_ned
        ref = self.reference
        log.add(t, north=eta[:, 0], east=eta[:, 1], depth=eta[:, 2], psi=eta[:, 5],
                nav_north=self.nav_ne[:, 0], nav_east=self.nav_ne[:, 1], nav_depth=self.nav_depth,
                along_true=along, cross_true=cross, cross_nav=self.cross_nav,
                heading_ref=ref['heading'], state=ref['state'], target=ref['target'],
                surface=ref['surface'], vbs_phase=self._vbs_phase(), current_north=cur[:, 0],
                current_east=cur[:, 1])


def simulate(scenarios: Sequence[GliderScenario], duration_s: float, **kw) -> MissionLog:
    """Build a MissionSimulator for ``scenarios`` and run it (keywords: schedule,
    autopilot_params, plant_params, record_period_s, stop_when_done, progress)."""
    run_kw = {k: kw.pop(k) for k in ('stop_when_done', 'progress') if k in kw}
    return MissionSimulator(scenarios, **kw).run(duration_s, **run_kw)
