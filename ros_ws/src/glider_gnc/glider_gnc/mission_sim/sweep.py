"""Batches of the Table 4.1 current sweep, optionally in worker processes.

The runs of a sweep are split into ``workers`` batches; each batch is one MissionSimulator
(the per-tick cost grows less than linearly with the batch size, so two batches on two
cores take a little more than half the wall time of one). The worker function lives here, in an importable package module,
so that a worker process can unpickle it whatever the caller's ``__main__`` is (a script, a
test that loaded the script under another name, an interactive session).
"""
from __future__ import annotations

import math
import multiprocessing
import os
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from glider_msgs_py.progress import ProgressBar

from ..control import AutopilotParams, default_autopilot_params
from ..guidance.metrics import mean_abs
from ..guidance.mission import MissionParams, MissionState
from .log import MissionLog
from .simulator import MissionSimulator
from .thesis_cases import case3

CONVERGED_BAND_M = 10.0


@dataclass(frozen=True)
class SweepSettings:
    """What every run of a sweep shares.

    navigation: 'rnn' | 'slocum' | 'oracle' | 'truth' (feedback of the guidance);
    model_path: LSTM model file ('' = the shipped one); seed: the sweep's seed (each run flies
    ``thesis_cases.current_seed(seed, speed, direction)``);
    pump_kg: net buoyancy of dives/climbs (kg, thesis 0.3); pitch_deg: glide pitch (deg, 25).
    """
    navigation: str = 'rnn'
    model_path: str = ''
    seed: int = 1
    pump_kg: float = 0.3
    pitch_deg: float = 25.0


@dataclass(frozen=True)
class BatchResult:
    """rows: one dict per run (input order); t (T,) s; cross_true (T, N) m, NaN once done;
    wall_s: wall time of the slowest batch; cpu_s: CPU time summed over the batches."""
    rows: list[dict]
    t: np.ndarray
    cross_true: np.ndarray
    wall_s: float
    cpu_s: float


def autopilot_params(settings: SweepSettings) -> AutopilotParams | None:
    """None (the default autopilot) for the thesis' 0.3 kg / 25 deg, else the pump at
    +-pump_kg with the trims for pitch_deg found on the plant (glider_gnc.identification.trim)."""
    if settings.pump_kg == 0.3 and settings.pitch_deg == 25.0:
        return None
    from ..identification.trim import find_trim
    trim = find_trim(math.radians(settings.pitch_deg), settings.pump_kg, -settings.pump_kg)
    p = default_autopilot_params(trim_dive=trim.r_x_dive, trim_climb=trim.r_x_climb)
    return replace(p, vbs=replace(p.vbs, m_b_dive=settings.pump_kg, m_b_climb=-settings.pump_kg))


def converged_from(log: MissionLog, i: int, band_m: float = CONVERGED_BAND_M) -> float | None:
    """First time (s) after the first GPS re-initialisation at which the true |y_e| of glider i
    is within band_m: the end of the approach from the start offset and of the first dive with
    the current unknown (None: never)."""
    reinit = np.flatnonzero((log.state[:, i] == int(MissionState.REINIT)) & (log.t > 60.0))
    if reinit.size == 0:
        return None
    after = np.flatnonzero((np.arange(len(log.t)) > reinit[0])
                           & (np.abs(log.cross_true[:, i]) <= band_m))
    return float(log.t[after[0]]) if after.size else None


def speed_through_water(log: MissionLog) -> np.ndarray:
    """(N,) mean horizontal speed (m/s) through the water while submerged: the recorded ground
    velocity less the true current (nan for a glider that never dived)."""
    dt = np.diff(log.t)[:, None]
    vn = np.diff(log.north, axis=0) / dt - 0.5 * (log.current_north[1:] + log.current_north[:-1])
    ve = np.diff(log.east, axis=0) / dt - 0.5 * (log.current_east[1:] + log.current_east[:-1])
    sub = log.submerged()[1:] & log.submerged()[:-1] & (log.depth[1:] > 1.0)
    speed = np.hypot(vn, ve)
    count = sub.sum(axis=0)
    return np.where(count > 0, np.where(sub, speed, 0.0).sum(axis=0) / np.maximum(count, 1),
                    np.nan)


def run_rows(log: MissionLog, runs: Sequence[Mapping],
             seeds: Sequence[int] | None = None) -> list[dict]:
    """Per run (with its mission seed when ``seeds`` are given): mean/max |y_e| of the true
    position while following (thesis y_bar, paper eq. 20), the part of that mean gathered
    before convergence (the approach from the start offset and the first dive with the current
    unknown), the mean once converged, finished, mission time, surfacings, DR error at the
    fixes, the mean speed through the water (None: never dived)."""
    following = log.state != int(MissionState.DONE)
    water_speed = speed_through_water(log)
    out = []
    for i, r in enumerate(runs):
        m = following[:, i]
        fixes = [f['error_m'] for f in log.fixes if f['glider'] == i]
        t_conv = converged_from(log, i)
        late = m & (log.t >= t_conv) if t_conv is not None else np.zeros_like(m)
        early = m & ~late
        approach = (float(np.abs(log.cross_true[early, i]).sum() / max(int(m.sum()), 1))
                    if t_conv is not None else None)
        out.append({**r, **({'seed': int(seeds[i])} if seeds is not None else {}),
                    'mean_abs_cross_track_m': float(mean_abs(log.cross_true[:, i], m)),
                    'approach_contribution_m': approach,
                    'speed_through_water_mps': (float(water_speed[i]) if np.isfinite(water_speed[i])
                                                else None),
                    'max_abs_cross_track_m': float(np.max(np.abs(log.cross_true[m, i]),
                                                          initial=0.0)),
                    'converged_from_s': t_conv,
                    'mean_abs_cross_track_converged_m':
                        float(mean_abs(log.cross_true[:, i], late)) if late.any() else None,
                    'finished': bool(log.done()[i]),
                    'mission_time_s': float(log.t[m][-1]) if m.any() else 0.0,
                    'surfacings': int(log.surfacings()[i]),
                    'dr_error_at_fixes_mean_m': float(np.mean(fixes)) if fixes else None})
    return out


def fly_batch(runs: Sequence[Mapping], settings: SweepSettings, mission: MissionParams,
              duration_s: float, verbose: bool = True) -> BatchResult:
    """Fly ``runs`` (sweep_runs dicts) in one MissionSimulator batch for up to duration_s."""
    cpu0 = time.process_time()
    scenarios = case3(list(runs), settings.navigation, seed=settings.seed, mission=mission,
                      model_path=settings.model_path)
    sim = MissionSimulator(scenarios, autopilot_params=autopilot_params(settings))
    step = max(duration_s / 10.0, 1.0)
    marks = [0.0]
    bar = ProgressBar(duration_s)

    def progress(t, total):
        # a line every 10 % per batch (the workers share the terminal): sim time, rtf, eta
        if verbose and t >= marks[0]:
            print(f'  [{os.getpid()}, {len(runs)} runs] {bar.text(t)}', file=sys.stderr,
                  flush=True)
            marks[0] += step

    log = sim.run(duration_s, progress=progress)
    following = log.state != int(MissionState.DONE)
    rows = run_rows(log, runs, [sc.seed for sc in scenarios])
    return BatchResult(rows, log.t, np.where(following, log.cross_true, np.nan), log.wall_s,
                       time.process_time() - cpu0)


def _fly_batch_job(job: tuple) -> BatchResult:
    return fly_batch(*job)


def run_sweep(runs: Sequence[Mapping], settings: SweepSettings, mission: MissionParams,
              duration_s: float, workers: int = 1, verbose: bool = True) -> BatchResult:
    """Fly ``runs`` split round-robin into ``workers`` batches, each in its own process
    (workers == 1: in this process); results in the order of ``runs``."""
    runs = list(runs)
    workers = max(1, min(int(workers), len(runs)))
    chunks = [list(range(k, len(runs), workers)) for k in range(workers)]
    jobs = [([runs[i] for i in c], settings, mission, duration_s, verbose) for c in chunks]
    if workers == 1:
        results = [fly_batch(*jobs[0])]
    else:
        # spawn: the workers import this module afresh (no fork of a process with threads)
        with multiprocessing.get_context('spawn').Pool(workers) as pool:
            results = pool.map(_fly_batch_job, jobs)
    t = max((r.t for r in results), key=len)
    cross = np.full((len(t), len(runs)), np.nan)
    rows: list[dict] = [{} for _ in runs]
    for c, res in zip(chunks, results):
        for j, i in enumerate(c):
            rows[i] = res.rows[j]
            cross[:len(res.t), i] = res.cross_true[:, j]
    return BatchResult(rows, t, cross, max(r.wall_s for r in results),
                       sum(r.cpu_s for r in results))
