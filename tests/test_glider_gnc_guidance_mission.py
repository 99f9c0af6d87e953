"""Mission state machine of Algorithm 3: acceptance, surfacing, GPS fix, re-initialisation, end."""
import numpy as np
import pytest

from glider_gnc.guidance import (LosParams, Mission, MissionParams, MissionState as S,
                                 WaypointGuidance)

WPS = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])


def step(m, t, ne, depth=30.0, fix=False):
    return m.update(t, np.array([ne], dtype=float), np.array([depth]), np.array([fix]))


def test_reaching_a_waypoint_surfaces_waits_for_a_fix_and_dives_to_the_next_leg():
    m = Mission(MissionParams(acceptance_radius_m=10.0, fix_settle_s=5.0), WPS)
    assert step(m, 0.0, (0, 0)) == [] and m.state[0] == S.DIVING and m.target[0] == 1
    assert step(m, 1.0, (85.0, 3.0)) == []                       # 15.3 m away: not yet
    ev = step(m, 2.0, (92.0, 3.0))                               # 8.5 m: inside R
    assert [(e.from_state, e.to_state, e.target) for e in ev] == [(S.DIVING, S.SURFACING, 2)]
    assert 'waypoint 1 reached' in ev[0].reason
    assert m.surface_requested()[0] and m.leg_changed[0] and m.surfacings[0] == 1
    assert step(m, 3.0, (95.0, 5.0), depth=20.0) == []           # climbing
    ev = step(m, 4.0, (97.0, 6.0), depth=0.4)
    assert ev[0].to_state == S.AWAITING_FIX
    assert step(m, 30.0, (97.0, 6.0), depth=0.0) == []           # no fix yet
    ev = step(m, 31.0, (97.0, 6.0), depth=0.0, fix=True)
    assert ev[0].to_state == S.REINIT
    assert step(m, 33.0, (97.0, 6.0), depth=0.0, fix=False) == []  # fix lost: hold
    assert step(m, 35.0, (97.0, 6.0), depth=0.0, fix=False) == []
    ev = step(m, 36.0, (97.0, 6.0), depth=0.0, fix=True)         # 5 s after the first fix
    assert ev[0].to_state == S.DIVING and ev[0].target == 2
    assert not m.surface_requested()[0]
    assert m.dive_start_s[0] == 36.0


def test_a_fix_during_the_climb_goes_straight_to_reinit():
    m = Mission(MissionParams(acceptance_radius_m=10.0), WPS)
    step(m, 0.0, (95.0, 0.0))
    ev = step(m, 1.0, (96.0, 0.0), depth=0.0, fix=True)
    assert [e.to_state for e in ev] == [S.REINIT]


def test_last_waypoint_ends_the_mission_at_the_surface():
    m = Mission(MissionParams(acceptance_radius_m=10.0, fix_settle_s=0.0), WPS)
    step(m, 0.0, (98.0, 0.0))                    # waypoint 1 reached
    step(m, 1.0, (98.0, 0.0), depth=0.0, fix=True)
    step(m, 2.0, (98.0, 0.0), depth=0.0, fix=True)
    assert m.state[0] == S.DIVING and m.target[0] == 2
    ev = step(m, 3.0, (100.0, 95.0))
    assert ev[0].to_state == S.SURFACING and m.finished[0] and m.target[0] == 2
    step(m, 4.0, (100.0, 99.0), depth=0.0, fix=True)
    ev = step(m, 5.0, (100.0, 99.0), depth=0.0, fix=True)
    assert ev[0].to_state == S.DONE and 'last waypoint' in ev[0].reason
    for t in range(6, 20):                       # stays done, still wants the surface
        assert step(m, float(t), (100.0, 99.0), depth=0.0, fix=True) == []
    assert m.state[0] == S.DONE and m.surface_requested()[0]


def test_passing_the_waypoint_outside_the_circle_counts_only_with_pass_waypoint():
    for pass_wp, expected in ((True, S.SURFACING), (False, S.DIVING)):
        m = Mission(MissionParams(acceptance_radius_m=10.0, pass_waypoint=pass_wp), WPS)
        step(m, 0.0, (60.0, 30.0))
        step(m, 1.0, (101.0, 30.0))              # beyond the leg end, 30 m to the side
        assert m.state[0] == expected


def test_max_time_and_distance_submerged_surface_without_advancing():
    m = Mission(MissionParams(max_submerged_s=100.0), WPS)
    step(m, 0.0, (0.0, 0.0))
    assert step(m, 99.0, (20.0, 0.0)) == []
    ev = step(m, 100.0, (21.0, 0.0))
    assert ev[0].to_state == S.SURFACING and ev[0].reason == '100 s submerged'
    assert m.target[0] == 1
    m = Mission(MissionParams(max_submerged_distance_m=50.0), WPS)
    for k in range(6):
        step(m, float(k), (10.0 * k, 0.0))
    assert m.state[0] == S.SURFACING and m.target[0] == 1
    assert m.dive_distance_m[0] == pytest.approx(50.0)


def test_no_fix_within_the_timeout_dives_on():
    m = Mission(MissionParams(fix_timeout_s=60.0, max_submerged_s=10.0), WPS)
    step(m, 0.0, (0.0, 0.0))
    step(m, 10.0, (3.0, 0.0))                    # limit -> SURFACING
    step(m, 11.0, (3.0, 0.0), depth=0.0)         # -> AWAITING_FIX at t = 11
    assert step(m, 70.0, (3.0, 0.0), depth=0.0) == []
    ev = step(m, 71.0, (3.0, 0.0), depth=0.0)
    assert ev[0].to_state == S.DIVING and 'no GPS fix within 60 s' in ev[0].reason


def test_batch_gliders_are_independent():
    p = MissionParams(acceptance_radius_m=10.0, max_submerged_s=50.0)
    tracks = [[(0, 0), (95, 0), (96, 1), (96, 1)],
              [(0, 0), (10, 0), (20, 0), (30, 0)],
              [(0, 0), (50, 0), (50, 0), (50, 0)]]
    depths = [[30, 30, 0, 0], [30, 30, 30, 30], [30, 30, 0.5, 0]]
    fixes = [[0, 0, 1, 1], [0, 0, 0, 0], [0, 0, 0, 1]]
    times = [0.0, 30.0, 60.0, 70.0]
    batch = Mission(p, WPS, n=3)
    singles = [Mission(p, WPS) for _ in range(3)]
    for k, t in enumerate(times):
        batch.update(t, np.array([tr[k] for tr in tracks], dtype=float),
                     np.array([d[k] for d in depths], dtype=float),
                     np.array([f[k] for f in fixes], dtype=bool))
        for i, m in enumerate(singles):
            step(m, t, tracks[i][k], depths[i][k], bool(fixes[i][k]))
    assert list(batch.state) == [m.state[0] for m in singles]
    assert list(batch.target) == [m.target[0] for m in singles]
    assert len(set(batch.state)) == 3             # the three ended in different states


def test_per_glider_waypoints_and_replacement_while_running():
    wps = np.stack([WPS, WPS[:, ::-1]])          # second glider: mirrored path
    g = WaypointGuidance(LosParams('ilos', 10.0, 0.05), MissionParams(), wps, n=2)
    out = g.step(0.0, np.array([[0.0, 5.0], [5.0, 0.0]]), np.full(2, 10.0), np.zeros(2, bool))
    np.testing.assert_allclose(out.cross_m, [5.0, -5.0])
    g.step(10.0, np.array([[0.0, 5.0], [5.0, 0.0]]), np.full(2, 10.0), np.zeros(2, bool))
    assert np.all(g.los.sigma != 0.0)
    g.set_waypoints(np.array([[0.0, 0.0], [0.0, 500.0]]))
    assert np.all(g.los.sigma == 0.0) and g.waypoints.shape == (2, 2, 2)
    out = g.step(11.0, np.array([[0.0, 5.0], [5.0, 0.0]]), np.full(2, 10.0), np.zeros(2, bool))
    np.testing.assert_allclose(out.cross_m, [0.0, -5.0], atol=1e-12)
    np.testing.assert_allclose(out.heading_ned, [np.pi / 2, np.pi / 2 + np.arctan(0.5)])
    with pytest.raises(ValueError, match='back'):
        g.step(5.0, np.zeros((2, 2)), np.zeros(2), np.zeros(2, bool))


def test_ilos_integral_frozen_at_the_surface_and_reset_on_a_new_leg():
    g = WaypointGuidance(LosParams('ilos', 10.0, 0.05), MissionParams(acceptance_radius_m=5.0,
                                                                      fix_settle_s=0.0), WPS)
    nofix = np.array([False])
    g.step(0.0, np.array([[10.0, 3.0]]), np.array([20.0]), nofix)
    g.step(1.0, np.array([[11.0, 3.0]]), np.array([20.0]), nofix)
    s1 = g.los.sigma[0]
    assert s1 == pytest.approx(3.0 * 10 / (100 + 9))
    g.mission.state[:] = S.AWAITING_FIX          # at the surface waiting: no integration
    g.step(2.0, np.array([[11.0, 3.0]]), np.array([0.0]), nofix)
    assert g.los.sigma[0] == s1
    g.mission.state[:] = S.DIVING
    g.step(3.0, np.array([[98.0, 3.0]]), np.array([20.0]), nofix)   # reached: new leg
    assert g.mission.target[0] == 2
    # sigma restarted on the new leg: one Euler step of its own cross-track error
    y_new = 2.0                                  # leg 1->2 heads east: 2 m south is starboard
    assert g.los.sigma[0] == pytest.approx(y_new * 10 / (100 + y_new ** 2))


def test_mission_params_validation():
    with pytest.raises(ValueError, match='depth_min_m'):
        MissionParams(depth_min_m=70.0, depth_max_m=60.0)
    with pytest.raises(ValueError, match='acceptance_radius_m'):
        MissionParams(acceptance_radius_m=0.0)
    with pytest.raises(ValueError, match='pitch_abs_deg'):
        MissionParams(pitch_abs_deg=50.0)


def test_start_at_the_surface_waits_for_a_fix_and_the_first_dive_is_short():
    p = MissionParams(first_dive_max_s=200.0, max_submerged_s=900.0, fix_settle_s=5.0)
    m = Mission(p, WPS, n=2)
    ev = m.update(0.0, np.zeros((2, 2)), np.array([0.0, 20.0]), np.zeros(2, bool))
    assert [(e.vehicle, e.to_state, e.reason) for e in ev] == [(0, S.AWAITING_FIX,
                                                                'start at the surface')]
    assert list(m.state) == [S.AWAITING_FIX, S.DIVING] and list(m.dives) == [0, 1]
    m.update(30.0, np.zeros((2, 2)), np.array([0.0, 20.0]), np.array([True, False]))
    m.update(35.0, np.zeros((2, 2)), np.array([0.0, 20.0]), np.array([True, False]))
    assert list(m.state) == [S.DIVING, S.DIVING] and list(m.dives) == [1, 1]
    # glider 1's first dive began at t = 0, glider 0's at t = 35: both limited to 200 s
    m.update(200.0, np.zeros((2, 2)), np.full(2, 20.0), np.zeros(2, bool))
    assert list(m.state) == [S.DIVING, S.SURFACING]
    ev = m.update(235.0, np.zeros((2, 2)), np.full(2, 20.0), np.zeros(2, bool))
    assert ev[0].vehicle == 0 and ev[0].reason == '200 s submerged'
    # the second dive of glider 1 has the normal limit
    m.update(240.0, np.zeros((2, 2)), np.zeros(2), np.ones(2, bool))
    m.update(245.0, np.zeros((2, 2)), np.zeros(2), np.ones(2, bool))
    assert m.state[1] == S.DIVING and m.dives[1] == 2 and m.dive_start_s[1] == 245.0
    m.update(1144.0, np.zeros((2, 2)), np.full(2, 20.0), np.zeros(2, bool))
    assert m.state[1] == S.DIVING
    m.update(1145.0, np.zeros((2, 2)), np.full(2, 20.0), np.zeros(2, bool))
    assert m.state[1] == S.SURFACING
    never = Mission(MissionParams(start_with_fix=False), WPS)
    never.update(0.0, np.zeros((1, 2)), np.zeros(1), np.zeros(1, bool))
    assert never.state[0] == S.DIVING


def test_dive_limits_grow_from_the_first_dive_to_the_maximum():
    m = Mission(MissionParams(first_dive_max_s=150.0, dive_growth=2.0, max_submerged_s=1000.0),
                WPS, n=5)
    m.dives[:] = [0, 1, 2, 3, 5]
    np.testing.assert_allclose(m.dive_limit_s(), [150.0, 150.0, 300.0, 600.0, 1000.0])
    flat = Mission(MissionParams(first_dive_max_s=150.0, max_submerged_s=1000.0), WPS, n=2)
    flat.dives[:] = [1, 4]
    np.testing.assert_allclose(flat.dive_limit_s(), [150.0, 1000.0])
    free = Mission(MissionParams(first_dive_max_s=150.0), WPS, n=2)
    free.dives[:] = [1, 2]
    np.testing.assert_allclose(free.dive_limit_s(), [150.0, 0.0])
    with pytest.raises(ValueError, match='dive_growth'):
        MissionParams(dive_growth=0.5)


def test_an_autopilot_abort_ends_the_mission_for_good():
    m = Mission(MissionParams(acceptance_radius_m=10.0, fix_settle_s=0.0), WPS, n=2)
    m.update(0.0, np.array([[10.0, 0.0], [10.0, 0.0]]), np.array([30.0, 30.0]),
             np.array([False, False]))
    ev = m.abort(5.0, np.array([False, True]), 'autopilot aborted to the surface: no usable imu')
    assert [(e.vehicle, e.from_state, e.to_state, e.target) for e in ev] == [(1, S.DIVING, S.ABORTED, 1)]
    assert list(m.surface_requested()) == [False, True]
    assert m.abort(6.0, np.array([False, True]), 'again') == []      # latched once
    # reaching the waypoint, surfacing with a fix, a new path: glider 0 goes on, 1 stays
    ev = m.update(7.0, np.array([[98.0, 0.0], [98.0, 0.0]]), np.array([0.0, 0.0]),
                  np.array([True, True]))
    assert {e.vehicle for e in ev} == {0} and m.state[1] == S.ABORTED
    m.set_waypoints(WPS[::-1].copy())
    for t in range(8, 30):
        assert all(e.vehicle == 0 for e in m.update(float(t), np.array([[0.0, 0.0], [0.0, 0.0]]),
                                                    np.array([0.0, 0.0]), np.array([True, True])))
    assert m.state[1] == S.ABORTED and m.surface_requested()[1] and m.state[0] != S.ABORTED


def test_waypoint_guidance_asks_an_aborted_glider_for_the_surface_and_freezes_the_integral():
    g = WaypointGuidance(LosParams(law='ilos', lookahead_m=10.0, ki=0.1), MissionParams(), WPS)
    g.step(0.0, np.array([[10.0, 5.0]]), np.array([30.0]), np.array([False]))
    (tr,) = g.abort(1.0, np.array([True]), 'autopilot aborted to the surface: no usable depth')
    assert tr.to_state == S.ABORTED
    sigma = g.los.sigma.copy()
    out = g.step(2.0, np.array([[12.0, 5.0]]), np.array([30.0]), np.array([False]))
    assert out.surface[0] and out.state[0] == S.ABORTED and out.transitions == []
    np.testing.assert_array_equal(g.los.sigma, sigma)
