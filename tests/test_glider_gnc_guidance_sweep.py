"""Current-sweep batches: worker processes give what the same batches give in-process."""
import numpy as np
import pytest

from glider_gnc.mission_sim.sweep import SweepSettings, fly_batch, run_sweep
from glider_gnc.mission_sim.thesis_cases import current_seed, dr_mission, sweep_runs


def test_each_current_of_the_sweep_has_its_own_seed_shared_by_both_laws():
    runs = sweep_runs()
    seeds = {(r['law'], r['speed_mps'], r['direction_deg']):
             current_seed(1, r['speed_mps'], r['direction_deg']) for r in runs}
    assert len(set(seeds.values())) == 21                   # 3 speeds x 7 directions
    assert all(seeds[('los', v, d)] == s for (law, v, d), s in seeds.items())
    assert current_seed(1, 0.2, 90.0) == 1_200_090 and current_seed(3, 0.1, 330.0) == 3_100_330


@pytest.mark.slow
def test_worker_processes_reproduce_the_in_process_batches():
    runs = sweep_runs((0.4,), (90.0, 270.0), ('ilos',))
    settings = SweepSettings(navigation='slocum', seed=2)
    mission = dr_mission(first_dive_s=30.0)
    pooled = run_sweep(runs, settings, mission, 60.0, workers=2, verbose=False)
    assert [(r['law'], r['direction_deg']) for r in pooled.rows] == [('ilos', 90.0),
                                                                   ('ilos', 270.0)]
    for i, run in enumerate(runs):          # round-robin: run i is alone in batch i
        alone = fly_batch([run], settings, mission, 60.0, verbose=False)
        np.testing.assert_array_equal(pooled.cross_true[:len(alone.t), i], alone.cross_true[:, 0])
        assert pooled.rows[i] == alone.rows[0]
    # both in one batch: the same figures (each run's noise is its current's seed)
    together = fly_batch(runs, settings, mission, 60.0, verbose=False)
    assert together.rows == pooled.rows
    assert [r['seed'] for r in pooled.rows] == [2_400_090, 2_400_270]
    # opposite cross currents push the gliders to opposite sides of their start offset
    assert pooled.rows[0]['mean_abs_cross_track_m'] != pooled.rows[1]['mean_abs_cross_track_m']
    assert pooled.cpu_s > 0.0 and pooled.wall_s > 0.0


def _synthetic_log(states):
    """Two gliders, 1 Hz, 100 s: glider 0 at 0.3 m/s north through a 0.1 m/s eastward current,
    glider 1 held at its start against a 0.2 m/s current towards south (0.2 m/s through water);
    y_e = 20 m for 70 s, then 1 m."""
    from glider_gnc.mission_sim.log import SERIES, MissionLog
    t = np.arange(101.0)
    series = {k: np.zeros((t.size, 2)) for k in SERIES}
    series['north'][:, 0] = 0.3 * t
    series['east'][:, 0] = 0.1 * t
    series['current_east'][:, 0] = 0.1
    series['current_north'][:, 1] = -0.2
    series['depth'][:] = 20.0
    series['cross_true'][:] = np.where(t < 70.0, 20.0, 1.0)[:, None]
    series['state'][:] = states
    return MissionLog(t, series)


def test_speed_through_water_removes_the_current():
    from glider_gnc.mission_sim.sweep import speed_through_water
    from glider_gnc.guidance.mission import MissionState
    log = _synthetic_log(int(MissionState.DIVING))
    np.testing.assert_allclose(speed_through_water(log), [0.3, 0.2], atol=1e-12)


def test_approach_contribution_is_the_part_of_the_mean_before_convergence():
    from glider_gnc.guidance.mission import MissionState
    from glider_gnc.mission_sim.sweep import run_rows
    states = np.full((101, 2), int(MissionState.DIVING))
    states[65] = int(MissionState.REINIT)         # the first fix; back within 10 m at t = 70 s
    rows = run_rows(_synthetic_log(states), [{'run': 0}, {'run': 1}])
    for r in rows:
        assert r['converged_from_s'] == 70.0
        # 70 samples of 20 m among 101: 1400/101 m of the mean; the other 31 at 1 m
        assert r['approach_contribution_m'] == pytest.approx(1400.0 / 101.0)
        assert r['mean_abs_cross_track_m'] == pytest.approx((1400.0 + 31.0) / 101.0)
        assert r['mean_abs_cross_track_converged_m'] == pytest.approx(1.0)
