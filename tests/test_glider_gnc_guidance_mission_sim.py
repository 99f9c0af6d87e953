"""Batch mission simulator: schedule, start at the surface, determinism, batch independence."""
import numpy as np
import pytest

from glider_gnc.guidance import LosParams, MissionParams, MissionState as S
from glider_gnc.mission_sim import GliderScenario, MissionSimulator, Schedule, simulate
from glider_gnc.mission_sim.simulator import PerGliderCurrent, build_current

PATH = ((0.0, 0.0), (2000.0, 0.0))


def scenario(**kw):
    base = dict(start_ne_m=(0.0, 10.0), waypoints_ne_m=PATH, navigation='truth',
                current={'type': 'constant', 'speed_mps': 0.1, 'direction_deg': 90.0},
                los=LosParams('ilos', 15.0, 0.05), mission=MissionParams(), seed=3)
    base.update(kw)
    return GliderScenario(**base)


def test_schedule_and_scenario_validation():
    s = Schedule()
    assert [s.ticks(r) for r in (s.pressure_hz, s.gps_hz, s.nav_hz, s.guidance_hz,
                                 s.autopilot_hz)] == [5, 10, 5, 10, 5]
    with pytest.raises(ValueError, match='whole number'):
        Schedule(guidance_hz=3.0)
    with pytest.raises(ValueError, match='navigation'):
        scenario(navigation='dvl')
    with pytest.raises(ValueError, match='noise_scale'):
        scenario(noise_scale=-1.0)
    one = scenario(waypoints_ne_m=((500.0, 0.0),))
    np.testing.assert_allclose(one.path(), [[0.0, 10.0], [500.0, 0.0]])


def test_currents_are_vectorised_when_constant_and_stacked_otherwise():
    a = scenario()
    b = scenario(current={'type': 'tidal', 'speed_mps': 0.1, 'direction_deg': 0.0,
                          'amplitude_mps': 0.2, 'period_h': 12.0})
    c = build_current([a, a])
    assert not isinstance(c, PerGliderCurrent)
    mixed = build_current([a, b])
    assert isinstance(mixed, PerGliderCurrent)
    v = mixed.velocity_ned(0.0, np.zeros((2, 3)))
    np.testing.assert_allclose(v[0], [0.0, 0.1, 0.0], atol=1e-12)
    np.testing.assert_allclose(v[1], [0.3, 0.0, 0.0], atol=1e-12)


@pytest.mark.slow
def test_start_fix_first_dive_and_determinism():
    sc = [scenario(mission=MissionParams(depth_max_m=30.0))]
    log = simulate(sc, 320.0)
    ev = [(e.from_state, e.to_state) for e in log.events]
    assert ev[:3] == [(S.DIVING, S.AWAITING_FIX), (S.AWAITING_FIX, S.REINIT), (S.REINIT, S.DIVING)]
    t_fix = log.events[1].t_s
    assert 28.0 <= t_fix <= 32.0                   # the GPS time to fix at the surface
    assert log.events[2].t_s == t_fix + 5.0         # fix_settle_s
    dive = log.t > t_fix + 90.0                   # the inflection from the surface is slow
    assert log.depth[dive, 0].max() == pytest.approx(30.0, abs=3.0)   # cycles in the band
    assert log.depth[dive, 0].min() > 2.0
    assert np.all(log.surface[log.state[:, 0] == S.DIVING, 0] == 0)
    again = simulate(sc, 320.0)
    np.testing.assert_array_equal(again.north, log.north)
    np.testing.assert_array_equal(again.cross_true, log.cross_true)


@pytest.mark.slow
def test_a_glider_flies_the_same_alone_and_in_a_batch():
    a = scenario(navigation='slocum', seed=5)
    b = scenario(navigation='slocum', seed=6, start_ne_m=(0.0, -30.0),
                 current={'type': 'constant', 'speed_mps': 0.2, 'direction_deg': 200.0})
    # c shares a's seed (one sensor group in the batch) but flies another current
    c = scenario(navigation='slocum', seed=5, start_ne_m=(0.0, 40.0),
                 current={'type': 'constant', 'speed_mps': 0.15, 'direction_deg': 10.0})
    alone = simulate([a], 200.0)
    alone_c = simulate([c], 200.0)
    batch = simulate([b, a, c], 200.0)
    for col, one in ((1, alone), (2, alone_c)):
        np.testing.assert_allclose(batch.north[:, col], one.north[:, 0], rtol=0, atol=1e-9)
        np.testing.assert_allclose(batch.nav_east[:, col], one.nav_east[:, 0], rtol=0, atol=1e-9)
    assert np.max(np.abs(batch.east[:, 0] - batch.east[:, 1])) > 5.0
    assert np.max(np.abs(batch.east[:, 2] - batch.east[:, 1])) > 5.0
