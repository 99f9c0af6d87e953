"""Constant-bearing guidance (eq. 5.2-5.9, Lyapunov argument 5.20-5.24), stand-off, tracker."""
import math

import numpy as np
import pytest

from usv_tracker.cb_guidance import (CbParams, approach_velocity, cb_velocity, decompose_direct,
                                     decompose_los, track_errors)
from usv_tracker.cb_tracker import ConstantBearingTracker, TrackerParams
from usv_tracker.standoff import StandoffLogic, StandoffParams

CB = CbParams()


def target_motion(t):
    """A manoeuvring target (N = 3): circle, straight line, zig-zag; position and velocity."""
    w = 0.3 / 25.0
    p = np.array([[25 * math.sin(w * t), 25 * (1 - math.cos(w * t)) + 0.15 * t],
                  [0.35 * t, 0.15 * t],
                  [0.3 * t, 20 * math.sin(0.01 * t)]])
    v = np.array([[0.3 * math.cos(w * t), 0.3 * math.sin(w * t) + 0.15],
                  [0.35, 0.15],
                  [0.3, 0.2 * math.cos(0.01 * t)]])
    return p, v


def test_lyapunov_function_decreases_at_the_rate_of_eq_5_24():
    """Interceptor kinematics nu_u = nu_d: V = |P~|^2 / 2 obeys dV/dt = -U_a |P~|^2 / sqrt(.)."""
    dt = 0.02
    p_u = np.array([[-100.0, 50.0], [-100.0, -35.0], [80.0, 90.0]])
    p_t, v_t = target_motion(0.0)
    v_prev = 0.5 * np.sum((p_t - p_u) ** 2, axis=1)
    for k in range(1, 30001):
        t = k * dt
        nu_d = cb_velocity(*target_motion(t - dt), p_u, CB)
        # midpoint rule for both vehicles: exact enough to compare rates
        p_t_mid, v_t_mid = target_motion(t - dt / 2)
        p_u_mid = p_u + dt / 2 * nu_d
        nu_mid = cb_velocity(p_t_mid, v_t_mid, p_u_mid, CB)
        p_u = p_u + dt * nu_mid
        p_t, v_t = target_motion(t)
        rel = p_t - p_u
        v_now = 0.5 * np.sum(rel ** 2, axis=1)
        rel_mid = p_t_mid - p_u_mid
        n2 = np.sum(rel_mid ** 2, axis=1)
        expected = -CB.approach_speed_mps * n2 / np.sqrt(n2 + CB.transient_m ** 2)
        assert np.all(v_now <= v_prev + 1e-12)
        if k % 997 == 0:
            assert np.allclose((v_now - v_prev) / dt, expected, rtol=1e-3, atol=1e-9)
        v_prev = v_now
    assert np.all(np.sqrt(2 * v_now) < 1e-3)   # the origin is attractive


def test_approach_velocity_is_bounded_by_the_approach_speed():
    rel = np.array([[1e4, 0.0], [3.0, -4.0], [0.0, 0.0]])
    va = approach_velocity(rel, CB)
    speed = np.hypot(*va.T)
    assert np.all(speed < CB.approach_speed_mps)
    assert speed[0] == pytest.approx(CB.approach_speed_mps, rel=1e-6)
    assert speed[1] == pytest.approx(0.5 * 5 / math.sqrt(25 + 100))
    assert speed[2] == 0.0


def test_direct_decomposition_recovers_nu_d():
    nu_d = np.array([[0.3, 0.4], [-0.2, 0.1], [0.0, -0.5]])
    speed, chi = decompose_direct(nu_d, CB)
    assert np.allclose(np.stack([speed * np.cos(chi), speed * np.sin(chi)], axis=1), nu_d)


def test_los_decomposition_geometry():
    p_t = np.zeros((5, 2))
    v_t = np.tile([0.3, 0.0], (5, 1))                   # target heading north
    p_u = np.array([[-50.0, 0.0],                       # behind, on the line
                    [-50.0, 5.0],                       # behind, 5 m to starboard (east)
                    [-50.0, -5.0],                      # behind, 5 m to port
                    [100.0, 0.0],                       # ahead on the line
                    [-50.0, 60.0]])                     # far off the line, behind
    x_e, y_e = track_errors(p_t, np.zeros(5), p_u)
    assert np.allclose(x_e, p_u[:, 0]) and np.allclose(y_e, p_u[:, 1])
    nu_d = cb_velocity(p_t, v_t, p_u, CB)
    speed, chi = decompose_los(nu_d, p_t, v_t, p_u, CB)
    assert chi[0] == pytest.approx(0.0) and speed[0] == pytest.approx(np.hypot(*nu_d[0]))
    assert chi[1] == pytest.approx(-math.atan(5.0 / CB.lookahead_m))     # steer back to port
    assert chi[2] == pytest.approx(math.atan(5.0 / CB.lookahead_m))
    # ahead of a target slower than U_a: nu_d points back, so stop and let it come
    assert speed[3] == 0.0
    # far off the line the LOS course is steep; the along-track demand needs the full |nu_d|
    assert chi[4] == pytest.approx(-math.atan(60.0 / CB.lookahead_m))
    assert speed[4] == pytest.approx(np.hypot(*nu_d[4]))
    assert speed[1] <= np.hypot(*nu_d[1]) + 1e-12


def test_los_decomposition_falls_back_to_direct_for_a_still_target():
    p_t, v_t, p_u = np.zeros((1, 2)), np.zeros((1, 2)), np.array([[30.0, 40.0]])
    nu_d = cb_velocity(p_t, v_t, p_u, CB)
    assert np.allclose(decompose_los(nu_d, p_t, v_t, p_u, CB), decompose_direct(nu_d, CB))


@pytest.mark.parametrize('decomposition', ['los', 'direct'])
def test_unicycle_with_either_decomposition_converges_on_a_straight_target(decomposition):
    """A kinematic vessel that flies the course and speed references reaches the target."""
    p = TrackerParams(decomposition=decomposition)
    tr = ConstantBearingTracker(1, p)
    p_u, psi, surge = np.array([[-100.0, -35.0]]), np.array([-math.pi / 2]), 0.0
    dist = []
    for k in range(4000):
        t = 0.5 * k
        p_t, v_t = np.array([[0.35 * t, 0.15 * t]]), np.array([[0.35, 0.15]])
        out = tr.step(0.5, p_t, v_t, np.array([1.0]), np.array([True]), p_u, psi,
                      np.array([[surge, 0.0]]))
        surge = float(out.surge[0])
        # first-order heading response (time constant 2 s), surge as commanded
        psi = psi + 0.5 / 2.0 * np.arctan2(np.sin(out.heading - psi), np.cos(out.heading - psi))
        p_u = p_u + 0.5 * out.surge[:, None] * np.stack([np.cos(psi), np.sin(psi)], axis=1)
        dist.append(float(np.hypot(*(p_t - p_u)[0])))
    assert dist[0] > 100.0 and max(dist[-1000:]) < 1.0


def test_crab_angle_compensation_points_the_bow_upstream():
    tr = ConstantBearingTracker(1, TrackerParams(decomposition='direct', crab_filter_time_s=0.5))
    p_t, v_t = np.array([[1000.0, 0.0]]), np.array([[0.3, 0.0]])
    p_u, psi = np.zeros((1, 2)), np.zeros(1)
    vel_body = np.array([[0.8, 0.15]])                  # drifting to starboard in a cross current
    for _ in range(20):
        out = tr.step(0.5, p_t, v_t, np.array([1.0]), np.array([True]), p_u, psi, vel_body)
    beta = math.atan2(0.15, 0.8)
    assert tr.crab[0] == pytest.approx(beta, rel=1e-6)
    assert out.heading[0] == pytest.approx(-beta, rel=1e-6)             # course 0 = heading + beta
    assert out.surge[0] == pytest.approx(np.hypot(*out.nu_d[0]) * math.cos(beta))


def test_no_track_means_drift():
    tr = ConstantBearingTracker(2, TrackerParams())
    out = tr.step(0.5, np.zeros((2, 2)), np.zeros((2, 2)), np.full(2, np.inf), np.array([False, False]),
                  np.array([[10.0, 0.0], [0.0, 10.0]]), np.array([0.3, -1.0]), np.zeros((2, 2)))
    assert np.all(out.surge == 0.0) and np.allclose(out.heading, [0.3, -1.0]) and not out.active.any()


def test_standoff_hysteresis_and_aim_point():
    prm = StandoffParams(radius_m=100.0, follow_ratio=0.8)
    logic = StandoffLogic(1, prm)
    std, track = np.array([2.0]), np.array([True])
    seq = [(50.0, False), (99.0, False), (101.0, True), (70.0, True), (59.0, False), (90.0, False)]
    for d, following in seq:
        active, aim = logic.step(np.array([[d, 0.0]]), std, track)
        assert active[0] == following, d
    active, aim = logic.step(np.array([[0.0, 130.0]]), std, track)
    assert active[0] and np.allclose(aim, [[0.0, 130.0 - 80.0]])      # nearest point of R_f = 80 m
    active, aim = logic.step(np.array([[0.0, 75.0]]), std, track)
    assert active[0] and np.allclose(aim, 0.0)                         # inside R_f: match velocity
    # a lost track (large position std) is closed in on even inside the circle
    logic2 = StandoffLogic(1, prm)
    active, aim = logic2.step(np.array([[40.0, 0.0]]), np.array([30.0]), track)
    assert active[0] and np.allclose(aim, [[40.0 - 30.0, 0.0]])


def test_standoff_tracker_drifts_inside_the_radius():
    tr = ConstantBearingTracker(1, TrackerParams(mode='standoff'))
    out = tr.step(0.5, np.array([[50.0, 0.0]]), np.array([[0.3, 0.0]]), np.array([2.0]),
                  np.array([True]), np.zeros((1, 2)), np.array([0.2]), np.zeros((1, 2)))
    assert out.surge[0] == 0.0 and not out.active[0]


def test_bad_tracker_settings_are_named():
    with pytest.raises(ValueError, match='mode'):
        TrackerParams(mode='chase')
    with pytest.raises(ValueError, match='decomposition'):
        TrackerParams(decomposition='pure')
    with pytest.raises(ValueError, match='transient_m'):
        CbParams(transient_m=0.0)
    with pytest.raises(ValueError, match='idle_ratio'):
        StandoffParams(idle_ratio=0.97)
