"""Depth-averaged current estimation from DR-vs-GPS drift, alone and inside the DR estimator."""
import math
from dataclasses import replace

import numpy as np
import pytest

from glider_gnc.navigation import (CurrentEstimator, CurrentEstimatorParams, DeadReckoning,
                                   DeadReckoningParams, relative_velocity_ned)


def test_kalman_update_by_hand():
    p = CurrentEstimatorParams(prior_std_mps=0.2, random_walk_mps_per_sqrt_h=0.0,
                               velocity_error_std_mps=0.02, fix_std_m=4.0)
    est = CurrentEstimator(2, prior_ne=np.array([0.05, 0.0]), params=p)
    t_dive = 1000.0
    fix = np.array([[300.0, 200.0], [0.0, 0.0]])
    rel = np.array([[200.0, 250.0], [0.0, 0.0]])
    updated = est.update(t_dive, np.array([True, False]), fix, rel, np.array([t_dive, t_dive]))
    sample = (fix[0] - rel[0]) / t_dive  # (0.1, -0.05)
    r = 0.02 ** 2 + 2 * 4.0 ** 2 / t_dive ** 2
    gain = 0.04 / (0.04 + r)
    assert updated.tolist() == [True, False]
    assert np.allclose(est.estimate[0], [0.05 + gain * (0.1 - 0.05), gain * -0.05])
    assert est.variance[0] == pytest.approx((1 - gain) * 0.04)
    assert np.allclose(est.estimate[1], [0.05, 0.0]) and est.dives.tolist() == [1, 0]


def test_short_gaps_and_outliers_give_no_sample():
    est = CurrentEstimator(3)
    ok = est.update(50.0, np.ones(3, dtype=bool), np.array([[10.0, 0], [0, 0], [5000.0, 0]]),
                    np.zeros((3, 2)), np.array([50.0, 600.0, 600.0]))
    assert ok.tolist() == [False, True, False]  # too short, fine, 8 m/s is not a current


def test_random_walk_inflates_the_variance_between_dives():
    p = CurrentEstimatorParams(random_walk_mps_per_sqrt_h=0.1)
    est = CurrentEstimator(1, params=p)
    est.update(0.0, np.array([True]), np.array([[100.0, 0.0]]), np.zeros((1, 2)), np.array([1000.0]))
    v0 = est.variance_at(0.0)[0]
    assert est.variance_at(3600.0)[0] == pytest.approx(v0 + 0.01)


def _mission(current, bias=(0.0, 0.0), dives=4, dive_s=1200.0, surface_s=120.0, fix_delay_s=30.0,
             heading_deg=(60.0, 60.0, 60.0, 60.0), prior=None, seed=0):
    """Oracle DR with a biased relative velocity on a dive/surface cycle; GPS fixes 1 Hz while
    floating (after fix_delay_s), 3 m noise. Returns (dr, surfacing errors vs truth, events)."""
    rng = np.random.default_rng(seed)
    params = DeadReckoningParams(method='oracle')
    dr = DeadReckoning(1, params, initial_ne=np.zeros(2), prior_current_ne=prior)
    truth = np.zeros(2)
    dt = params.step_period_s
    t, events, true_errors = 0.0, [], []
    theta = math.radians(-25.0)
    body_true = np.array([0.4, 0.0, 0.0])
    for d in range(dives + 1):
        psi = math.radians(heading_deg[min(d, len(heading_deg) - 1)])
        for phase, length in (('surface', surface_s), ('dive', dive_s if d < dives else 0.0)):
            for k in range(int(round(length / dt))):
                t += dt
                floating = phase == 'surface'
                euler = np.array([[0.0, 0.0 if floating else theta, psi]])
                v_rel = np.zeros(2) if floating else relative_velocity_ned(
                    *body_true, 0.0, theta, psi)[:2]
                truth = truth + (v_rel + current) * dt
                fix = None
                if floating and k * dt >= fix_delay_s and k % 10 == 0:
                    fix = (truth + rng.normal(0.0, 3.0, 2))[None, :]
                body_obs = body_true + np.array([bias[0], bias[1], 0.0])
                dr.step(t, euler, np.zeros((1, 3)), np.zeros((1, 3)),
                        np.array([0.0 if floating else 30.0]), np.zeros((1, 3)), fix, body_obs[None])
                if dr.events.mask[0]:
                    events.append(dr.events.error_ne[0].copy())
                    true_errors.append(np.linalg.norm(dr.events.dr_ne[0] - truth))
    return dr, np.array(true_errors), np.array(events)


def test_constant_current_is_learned_after_the_first_dive():
    current = np.array([0.15, -0.10])
    dr, errors, events = _mission(current)
    assert len(errors) == 4 and dr.current.dives[0] == 4  # only the dives, not the 1 Hz fixes
    assert np.allclose(dr.current_ne[0], current, atol=0.01)
    first_expected = np.linalg.norm(current) * (1200.0 + 30.0)  # drift over the dive + fix delay
    assert errors[0] == pytest.approx(first_expected, rel=0.05)
    assert np.all(errors[1:] < 0.05 * errors[0])


def test_a_configured_prior_is_used_on_the_first_dive():
    current = np.array([0.15, -0.10])
    _, errors, _ = _mission(current, prior=current, dives=1)
    assert errors[0] < 10.0


def test_constant_observer_bias_on_a_straight_line_is_absorbed():
    # A surge bias along a fixed heading looks like a current: after one dive it is cancelled.
    dr, errors, _ = _mission(np.array([0.0, 0.2]), bias=(0.03, 0.0))
    assert errors[0] > 200.0 and np.all(errors[1:] < 10.0)


def test_bias_is_not_absorbed_when_the_heading_changes():
    _, errors, _ = _mission(np.array([0.0, 0.2]), bias=(0.03, 0.0),
                            heading_deg=(0.0, 90.0, 180.0, 270.0, 0.0))
    # the bias rotates with the heading; the estimate lags one dive behind
    assert np.all(errors[1:] > 0.03 * 1200.0)


def test_surfacing_log_scores_every_estimator_against_the_truth():
    from glider_gnc.navigation.evaluation import SurfacingLog, summarise
    params = DeadReckoningParams(method='oracle')
    ests = {'good': DeadReckoning(1, params, initial_ne=np.zeros(2)),
            'biased': DeadReckoning(1, params, initial_ne=np.zeros(2))}
    log = SurfacingLog(1)
    truth, dt, t = np.zeros(2), 0.1, 0.0
    theta, psi = math.radians(-25.0), 0.0
    body = np.array([0.4, 0.0, 0.0])
    for k in range(int(700 / dt)):
        t += dt
        floating = k * dt < 50 or k * dt > 650
        euler = np.array([[0.0, 0.0 if floating else theta, psi]])
        v = np.zeros(2) if floating else relative_velocity_ned(*body, 0.0, theta, psi)[:2]
        truth = truth + v * dt
        fix = truth[None] if floating and k % 10 == 0 else None
        for name, dr in ests.items():
            b = body + (np.array([0.02, 0, 0]) if name == 'biased' else 0.0)
            dr.step(t, euler, np.zeros((1, 3)), np.zeros((1, 3)), np.array([0.0 if floating else 30.0]),
                    np.zeros((1, 3)), fix, b[None])
        log.update(t, truth[None], np.array([fix is not None]), ests, np.zeros((1, 2)),
                   [{'mission': 'test'}])
    assert len(log.rows) == 1
    row = log.rows[0]
    dive_distance = 600.0 * 0.4 * math.cos(theta)
    assert row['distance_m'] == pytest.approx(dive_distance, rel=0.01)
    assert row['good_error_m'] < 1.0  # only the 2 Hz sampling of the dive start and end
    # the depth filter sees the 30 m step of this toy profile a few seconds late: rel 5 %
    assert row['biased_error_m'] == pytest.approx(0.02 * math.cos(theta) * 600.0, rel=0.05)
    assert row['biased_error_pct'] == pytest.approx(100 * row['biased_error_m'] / row['distance_m'])
    s = summarise(log.rows, ['good', 'biased'])
    assert s['surfacings'] == 1 and s['biased']['median_pct'] == pytest.approx(5.0, rel=0.05)


def _dives(estimator, current, starts, length_s=1500.0, gap_s=300.0):
    """Feed noise-free dives: no relative motion, the fixes show the integral of current(t)
    over each dive [t0, t0 + length_s]. Returns the dives' true mean currents."""
    means = []
    for t0 in starts:
        t1 = t0 + length_s
        ts = np.linspace(t0, t1, 2001)
        mean = np.trapezoid(np.array([current(x) for x in ts]), ts, axis=0) / length_s
        estimator.update(t1, np.array([True]), (mean * length_s)[None, :], np.zeros((1, 2)),
                         np.array([length_s]))
        means.append(mean)
    return means


def test_constant_model_uses_the_estimate_as_is():
    est = CurrentEstimator(2, np.array([0.1, -0.2]))
    assert est.at(123.0) is est.estimate


def test_trend_model_extrapolates_a_turning_current_where_the_constant_one_lags():
    from glider_gnc.navigation.current_estimation import current_estimator
    # an M2-like ellipse: 0.2 m/s turning with the 12.42 h period
    omega = 2.0 * math.pi / (12.42 * 3600.0)

    def tide(t):
        return np.array([0.2 * math.cos(omega * t), 0.2 * math.sin(omega * t)])

    starts = [k * 1800.0 for k in range(6)]
    errors = {}
    for model in ('constant', 'trend'):
        est = current_estimator(1, None, CurrentEstimatorParams(model=model, fix_std_m=3.0,
                                                                velocity_error_std_mps=0.003))
        _dives(est, tide, starts)
        # the next dive, 1800 s on: what the dead reckoning would integrate vs the truth
        t0 = starts[-1] + 1800.0
        ts = np.linspace(t0, t0 + 1500.0, 301)
        errors[model] = max(float(np.linalg.norm(est.at(t)[0] - tide(t))) for t in ts)
    # the constant model is one dive stale: up to |dc/dt| (2.8e-5 m/s^2) x 2550 s = 7 cm/s
    assert 0.03 < errors['constant'] < 0.1
    assert errors['trend'] < 0.4 * errors['constant']         # left: the curvature, ~1.3 cm/s


def test_trend_model_keeps_a_constant_current_and_a_zero_rate():
    from glider_gnc.navigation.current_trend import CurrentTrendEstimator
    est = CurrentTrendEstimator(1, None, CurrentEstimatorParams(model='trend'))
    assert np.all(est.at(1e4) == 0.0)                         # the prior, no rate yet
    _dives(est, lambda t: np.array([0.25, -0.1]), [k * 1800.0 for k in range(5)])
    np.testing.assert_allclose(est.estimate[0], [0.25, -0.1], atol=1e-4)
    assert np.all(np.abs(est.rate[0]) * 3600.0 < 1e-3)       # < 1 mm/s per hour
    np.testing.assert_allclose(est.at(est.t_ref[0] + 1800.0)[0], [0.25, -0.1], atol=1e-3)
    assert est.dives[0] == 5 and np.isfinite(est.t_ref[0])
    # the variance grows again away from the reference time
    assert est.variance_at(est.t_ref[0] + 3600.0)[0] > est.variance[0]


def test_unknown_current_model_is_named():
    with pytest.raises(ValueError, match='model'):
        CurrentEstimatorParams(model='harmonic')


def test_auto_model_picks_the_trend_in_a_tide_and_the_constant_in_a_steady_current():
    from glider_gnc.navigation.current_estimation import current_estimator
    from glider_gnc.navigation.current_trend import CurrentModelSelector
    omega = 2.0 * math.pi / (12.42 * 3600.0)
    rng = np.random.default_rng(3)
    noise = rng.normal(0.0, 0.003, (8, 2))          # dive-sample errors of a good observer

    params = CurrentEstimatorParams(model='auto', fix_std_m=3.0, velocity_error_std_mps=0.003)
    tide = current_estimator(1, None, params)
    assert isinstance(tide, CurrentModelSelector)
    _dives(tide, lambda t: np.array([0.2 * math.cos(omega * t), 0.2 * math.sin(omega * t)]),
           [k * 1800.0 for k in range(6)])
    assert tide.use_trend[0] and tide.dives[0] == 6
    np.testing.assert_array_equal(tide.at(12000.0), tide.trend.at(12000.0))
    # a steady current seen through noisy dive samples: the trend only adds the noise's slope
    steady = current_estimator(1, None, params)
    for k in range(8):
        t1 = k * 1800.0 + 1500.0
        sample = np.array([0.25, -0.1]) + noise[k]
        steady.update(t1, np.array([True]), (sample * 1500.0)[None, :], np.zeros((1, 2)),
                      np.array([1500.0]))
    assert not steady.use_trend[0]
    np.testing.assert_array_equal(steady.at(20000.0), steady.constant.at(20000.0))


def test_auto_model_takes_the_trend_from_a_tides_third_dive_and_not_in_steady_water():
    """The steady-current test: a tide is told from the second dive-to-dive difference on
    (the trend needs two samples), a steady current seen through dive-to-dive noise of the
    size of ``auto_change_std_mps`` is not taken for a changing one."""
    from glider_gnc.navigation.current_estimation import current_estimator
    omega = 2.0 * math.pi / (12.42 * 3600.0)
    params = CurrentEstimatorParams(model='auto', fix_std_m=3.0, auto_change_std_mps=0.003)
    # an M2 ellipse of 0.15 m/s on a 0.1 m/s mean: ~1.5 cm/s change from one dive to the next
    tide = current_estimator(1, None, params)
    uses = []
    for k in range(6):
        _dives(tide, lambda t: np.array([0.1 + 0.15 * math.cos(omega * t + 1.0),
                                         0.15 * math.sin(omega * t + 1.0)]), [k * 1800.0])
        uses.append(bool(tide.use_trend[0]))
    assert uses == [False, True, True, True, True, True]     # the trend from the third dive
    np.testing.assert_array_equal(tide.at(12000.0), tide.trend.at(12000.0))
    # steady currents, 400 gliders at once, sample noise as the test assumes (change + fixes):
    # rejected on ~2 % of the dives (nominal 1 %; consecutive differences share a sample)
    n, dives = 400, 8
    noise = math.sqrt(0.003 ** 2 + 2.0 * 3.0 ** 2 / 1500.0 ** 2)
    rng = np.random.default_rng(5)
    steady = current_estimator(n, None, params)
    chosen = np.zeros(n, dtype=int)
    for k in range(dives):
        sample = np.array([0.25, -0.1]) + rng.normal(0.0, noise, (n, 2))
        steady.update(k * 1800.0 + 1500.0, np.ones(n, dtype=bool), sample * 1500.0,
                      np.zeros((n, 2)), np.full(n, 1500.0))
        chosen += steady.use_trend
    assert 0.003 < chosen.sum() / (n * (dives - 2)) < 0.04
    constant = current_estimator(n, None, replace(params, model='constant'))
    rng = np.random.default_rng(5)
    for k in range(dives):
        sample = np.array([0.25, -0.1]) + rng.normal(0.0, noise, (n, 2))
        constant.update(k * 1800.0 + 1500.0, np.ones(n, dtype=bool), sample * 1500.0,
                        np.zeros((n, 2)), np.full(n, 1500.0))
    use = steady.use_trend
    np.testing.assert_array_equal(steady.at(20000.0)[~use], constant.at(20000.0)[~use])


def test_auto_model_parameters_are_checked():
    for bad in ({'auto_change_std_mps': -0.001}, {'auto_false_alarm': 0.0},
                {'auto_false_alarm': 0.6}, {'auto_memory': 1.0}):
        with pytest.raises(ValueError, match='auto_'):
            CurrentEstimatorParams(model='auto', **bad)
