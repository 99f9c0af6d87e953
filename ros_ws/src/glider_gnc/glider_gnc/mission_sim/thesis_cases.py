"""The path-following scenarios of thesis chapter 4 (L1082-L1142) as glider scenarios.

Case 1 (L1087): straight path (0, 0) -> (3000, 0), start (0, 20 m) heading pi/4, current
0.15 m/s towards pi/2, Lambda = 12 m, k_i = 0.05, true position feedback. Case 2 (L1101):
dead-reckoning feedback, the straight path from (0, 100 m) heading 0, and a zig-zag from the
origin, same current. Case 3 (L1119, Table 4.1): the straight line of case 2, 2 km long as in
the paper's conclusion (L1974), in currents of 0.1/0.2/0.4 m/s towards 0-330 deg with LOS and
ILOS. The thesis gives no look-ahead for cases
2-3 nor the zig-zag waypoints: the paper's Lambda = 15 m and a four-leg zig-zag of +-300 m are
used. Surfacing plan (not in the thesis, which surfaced only when the DR believed a waypoint
reached): a 300 s first dive to learn the current, then at most ``DIVE_S`` per dive, with
the 50 m acceptance radius of the mission config. The dead reckoning of cases 2-3 estimates
the current as the thesis does (``THESIS_CURRENT_MODEL``: the depth-averaged current of the
last dive, held), not with the mission default ``auto``; ``current_model=`` changes it.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np

from ..guidance.los import LosParams
from ..guidance.mission import MissionParams
from .scenario import GliderScenario

STRAIGHT = ((0.0, 0.0), (3000.0, 0.0))
SWEEP_PATH = ((0.0, 0.0), (2000.0, 0.0))   # the paper's "2 km displacements" (L1974)
ZIGZAG = ((0.0, 0.0), (600.0, 300.0), (1200.0, -300.0), (1800.0, 300.0), (2400.0, 0.0))
CASE_CURRENT = {'type': 'constant', 'speed_mps': 0.15, 'direction_deg': 90.0}
SWEEP_SPEEDS_MPS = (0.1, 0.2, 0.4)
SWEEP_DIRECTIONS_DEG = (0.0, 30.0, 90.0, 150.0, 210.0, 270.0, 330.0)
LOOKAHEAD_M, KI = 15.0, 0.05
FIRST_DIVE_S, DIVE_S = 300.0, 1200.0
THESIS_CURRENT_MODEL = 'constant'

# Table 4.1 of the thesis: mean cross-track error (m) per law, speed (m/s) and direction (deg).
THESIS_TABLE_4_1: dict[str, dict[float, tuple[float, ...]]] = {
    'ilos': {0.1: (21.0, 21.6, 32.5, 25.0, 22.2, 22.1, 21.9),
             0.2: (21.2, 22.4, 34.6, 25.9, 21.8, 20.1, 21.4),
             0.4: (21.1, 24.0, 32.5, 26.6, 23.0, 23.8, 20.7)},
    'los': {0.1: (21.5, 22.8, 25.7, 24.9, 22.9, 21.6, 22.6),
            0.2: (21.3, 22.1, 30.9, 25.8, 21.5, 21.4, 22.0),
            0.4: (21.4, 23.9, 31.1, 26.32, 22.6, 20.7, 21.0)},
}


def dr_mission(first_dive_s: float = FIRST_DIVE_S, dive_s: float = DIVE_S,
               acceptance_radius_m: float = 50.0, dive_growth: float = 1.0) -> MissionParams:
    """Mission parameters of the dead-reckoning cases (surfacing plan of the module doc)."""
    return MissionParams(acceptance_radius_m=acceptance_radius_m, first_dive_max_s=first_dive_s,
                         max_submerged_s=dive_s, dive_growth=dive_growth)


def case2(navigation: str = 'rnn', *, seed: int = 1, noise_scale: float = 1.0,
          mission: MissionParams | None = None, model_path: str = '',
          current_model: str = THESIS_CURRENT_MODEL) -> list[GliderScenario]:
    """[straight line from (0, 100 m), zig-zag from the origin] with dead-reckoning feedback."""
    m = mission or dr_mission()
    common = dict(current=CASE_CURRENT, los=LosParams('ilos', LOOKAHEAD_M, KI), mission=m,
                  navigation=navigation, model_path=model_path, noise_scale=noise_scale,
                  seed=seed, current_model=current_model)
    return [GliderScenario(start_ne_m=(0.0, 100.0), waypoints_ne_m=STRAIGHT, **common),
            GliderScenario(start_ne_m=(0.0, 0.0), waypoints_ne_m=ZIGZAG, **common)]


def sweep_runs(speeds: tuple[float, ...] = SWEEP_SPEEDS_MPS,
               directions: tuple[float, ...] = SWEEP_DIRECTIONS_DEG,
               laws: tuple[str, ...] = ('ilos', 'los')) -> list[dict[str, float | str]]:
    """The runs of Table 4.1 in a fixed order: [{'law', 'speed_mps', 'direction_deg'}]."""
    return [{'law': law, 'speed_mps': float(v), 'direction_deg': float(d)}
            for law in laws for v in speeds for d in directions]


def current_seed(seed: int, speed_mps: float, direction_deg: float) -> int:
    """The mission seed of a sweep run: seed * 10^6 + speed (mm/s) * 10^3 + direction (deg),
    e.g. 1 200 090 for 0.2 m/s towards 90 deg with seed 1. Each current has noise of its own
    (the sweep's runs are independent samples, and a run gives the same figures alone, in any
    batch and in the node graph); LOS and ILOS of one current share it (the laws meet the same
    noise)."""
    return (int(seed) * 1_000_000 + int(round(float(speed_mps) * 1000.0)) * 1000
            + int(round(float(direction_deg))) % 360)


def case3(runs: list[Mapping], navigation: str = 'rnn', *, seed: int = 1,
          noise_scale: float = 1.0, mission: MissionParams | None = None,
          path: tuple[tuple[float, float], ...] = SWEEP_PATH, model_path: str = '',
          gains_preset: str = 'thesis',
          current_model: str = THESIS_CURRENT_MODEL) -> list[GliderScenario]:
    """One glider per run of ``sweep_runs`` on the straight line of case 2, each with the
    seed ``current_seed(seed, ...)`` of its current."""
    m = mission or dr_mission()
    base = GliderScenario(start_ne_m=(0.0, 100.0), waypoints_ne_m=path, mission=m,
                          navigation=navigation, model_path=model_path,
                          noise_scale=noise_scale, seed=seed, gains_preset=gains_preset,
                          current_model=current_model)
    return [replace(base, los=LosParams(str(r['law']), LOOKAHEAD_M, KI),
                    current={'type': 'constant', 'speed_mps': float(r['speed_mps']),
                             'direction_deg': float(r['direction_deg'])},
                    seed=current_seed(seed, r['speed_mps'], r['direction_deg']))
            for r in runs]


def thesis_value(law: str, speed_mps: float, direction_deg: float) -> float:
    """The thesis' Table 4.1 entry (m) of a run."""
    row = THESIS_TABLE_4_1[law][float(speed_mps)]
    return row[SWEEP_DIRECTIONS_DEG.index(float(direction_deg))]


def cross_current(speed_mps: float, direction_deg: float, path_angle_deg: float = 0.0) -> float:
    """Component (m/s) of the current across a path heading ``path_angle_deg`` (to starboard)."""
    return float(speed_mps * np.sin(np.radians(direction_deg - path_angle_deg)))
