"""What one glider of a batch mission flies: start, path, current, guidance, navigation, noise.

``GliderScenario`` holds the same choices as a mission config's ``glider`` and ``current``
sections (``from_mission_config`` converts a validated config), so the batch simulator and the
node graph run the same mission from the same YAML.
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from glider_msgs_py.geodesy import Datum

from ..guidance.los import LosParams
from ..guidance.mission import MissionParams
from ..guidance.path import path_from_start, validate_waypoints
from ..navigation.current_estimation import CURRENT_MODELS

NAVIGATION_METHODS = ('truth', 'rnn', 'slocum', 'oracle')
PATH_ORIGINS = ('first_waypoint', 'start')


@dataclass(frozen=True)
class GliderScenario:
    """One glider's mission.

    start_ne_m (north, east) m, start_depth_m m, start_heading_deg deg (compass, NED).
    waypoints_ne_m: ((north, east), ...) m; path_origin: 'first_waypoint' (the list is the
      path; one waypoint: from the start) or 'start' (the first leg starts at the start).
    current: the ``current:`` mapping of a mission config (glider_sim.currents).
    los, mission: guidance parameters (eq. 4.6-4.10, Algorithm 3).
    navigation: 'truth' (guidance on the true position), 'rnn', 'slocum' or 'oracle'
      (dead reckoning, glider_gnc.navigation); model_path: LSTM model file ('' = shipped one);
      current_model: 'auto' (default) | 'constant' | 'trend' (the dead reckoning's current
        estimator).
    noise_scale: multiplies every sensor error (the sensor nodes' ``noise_scale``: 1 = Table
      3.1 IMU/AHRS, transducer and GPS errors, 0 = perfect sensors).
    gains_preset: autopilot gain table ('thesis' | 'paper'); seed: the mission seed.
    datum_deg: (lat, lon) deg WGS84 of the local NED origin; the GPS fixes pass through WGS84
      around it as the GPS and navigation nodes' NavSatFix messages do.
    """

    start_ne_m: tuple[float, float] = (0.0, 0.0)
    start_depth_m: float = 0.0
    start_heading_deg: float = 0.0
    waypoints_ne_m: tuple[tuple[float, float], ...] = ((0.0, 0.0), (1500.0, 0.0))
    path_origin: str = 'first_waypoint'
    current: Mapping[str, Any] = field(default_factory=lambda: {'type': 'none'})
    los: LosParams = field(default_factory=LosParams)
    mission: MissionParams = field(default_factory=MissionParams)
    navigation: str = 'rnn'
    model_path: str = ''
    current_model: str = 'auto'
    noise_scale: float = 1.0
    gains_preset: str = 'thesis'
    seed: int = 1
    datum_deg: tuple[float, float] = (59.9, 10.7)

    def __post_init__(self) -> None:
        if self.navigation not in NAVIGATION_METHODS:
            raise ValueError(f'navigation: {self.navigation!r} is not one of {NAVIGATION_METHODS}')
        if self.current_model not in CURRENT_MODELS:
            raise ValueError(f'current_model: {self.current_model!r} is not one of {CURRENT_MODELS}')
        if self.path_origin not in PATH_ORIGINS:
            raise ValueError(f'path_origin: {self.path_origin!r} is not one of {PATH_ORIGINS}')
        if not (np.isfinite(self.noise_scale) and self.noise_scale >= 0.0):
            raise ValueError(f'noise_scale: {self.noise_scale} must be a number >= 0')
        if not np.all(np.isfinite(self.start_ne_m)) or not np.isfinite(self.start_depth_m):
            raise ValueError('start_ne_m / start_depth_m must be finite')
        Datum(*self.datum_deg)                      # raises on a latitude/longitude out of range
        validate_waypoints(self.path(), 'waypoints_ne_m (with the start if prepended)')

    def path(self) -> np.ndarray:
        """The path (M, 2) the guidance follows (NED north/east m)."""
        w = np.asarray(self.waypoints_ne_m, dtype=float).reshape(-1, 2)
        if self.path_origin == 'start' or len(w) < 2:
            return path_from_start(np.asarray(self.start_ne_m, dtype=float), w)[0]
        return w


def from_mission_config(cfg: Mapping[str, Any], *, noise_scale: float = 1.0,
                        path_origin: str = 'first_waypoint') -> GliderScenario:
    """The glider scenario of a validated mission config (glider_msgs_py.mission_config)."""
    g = cfg['glider']
    s, gd = g['start'], g['guidance']
    band = g['depth_band_m']
    return GliderScenario(
        start_ne_m=(float(s['north_m']), float(s['east_m'])), start_depth_m=float(s['depth_m']),
        start_heading_deg=float(s['heading_deg']),
        waypoints_ne_m=tuple((float(n), float(e)) for n, e in g['waypoints']),
        path_origin=path_origin, current=dict(cfg['current']),
        los=LosParams(gd['law'], float(gd['lookahead_m']), float(gd['ki'])),
        mission=MissionParams(acceptance_radius_m=float(gd['acceptance_radius_m']),
                              pitch_abs_deg=float(gd['pitch_deg']), depth_min_m=float(band[0]),
                              depth_max_m=float(band[1]),
                              first_dive_max_s=float(gd['first_dive_max_s']),
                              max_submerged_s=float(gd['max_submerged_s']),
                              dive_growth=float(gd['dive_growth'])),
        navigation=g['navigation']['method'], model_path=g['navigation']['model'],
        current_model=g['navigation']['current_model'], noise_scale=noise_scale,
        seed=int(cfg['seed']),
        datum_deg=(float(cfg['datum']['lat']), float(cfg['datum']['lon'])))
