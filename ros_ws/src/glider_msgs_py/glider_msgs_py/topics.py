"""The registry of every topic of the node graph: name, type, frame, QoS, rate, who talks.

Nodes never spell a topic name: they take it from here (``TOPICS['glider_imu'].name``).
``scripts/topic_table.py`` renders this registry as ``docs/topics.md``.

Conventions (REP-103/105): world frame ``map`` is ENU; vehicle bodies ``glider/base_link`` and
``usv/base_link`` are FLU; quaternions rotate body to ``map``. Named setpoints and actuator
vectors travel as ``sensor_msgs/JointState`` (the standard stamped name -> value message); the
names and units of each are listed in ``JOINT_NAMES``. Angles in JointState are ENU/FLU like
the rest of the boundary: ``yaw`` is counter-clockwise from east (see ``frames.heading_to_yaw``).

Lockstep topics (``lockstep=True``) are periodic: the producer publishes exactly one message per
period, stamped with the sim time of the tick (stamps are multiples of the period, starting at
0). An absent measurement is still published, marked invalid in the message (NavSatFix
``status = NO_FIX`` with NaN coordinates; covariance[0] = -1 for the acoustic fixes; element 0
of all three Imu covariances = -1 for an IMU gap; see ``sensor_validity``), so consumers and
the clock's barrier always know what to wait for. Event topics are not part of the barrier.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class TopicSpec:
    """One topic of the graph.

    rate_hz: default rate of a lockstep topic (the producer's parameter may change it), None
    for event topics. qos: a profile name of ``glider_msgs_py.qos``.
    """

    key: str
    name: str
    msg_type: str
    frame_id: str
    qos: str
    rate_hz: float | None
    publisher: str
    subscribers: tuple[str, ...]
    description: str
    child_frame_id: str = ''
    lockstep: bool = True
    rate_param: str = ''
    extra: dict = field(default_factory=dict)


MAP = 'map'
GLIDER_BASE = 'glider/base_link'
USV_BASE = 'usv/base_link'
GLIDER_PATH_FRAME = 'glider/path'

# Names (and units) of the entries of the JointState topics, in order.
JOINT_NAMES: dict[str, tuple[tuple[str, str], ...]] = {
    # position = r_x (m, absolute, from CB along body x), gamma (rad, roll of the moving mass,
    # 0 = mass at the bottom, > 0 = right-hand rotation about body +x: the mass moves to port
    # and the glider rolls to port, thesis eq. 2.15/2.18; turn directions in
    # docs/glider_sim.md), m_b (kg, net buoyancy mass, > 0 heavy). velocity = their rates
    # (m/s, rad/s, kg/s).
    'glider_actuators': (('mass_shifter', 'm'), ('mass_roller', 'rad'), ('buoyancy_pump', 'kg')),
    # position = yaw_ref (rad, ENU), pitch_abs (rad, magnitude of the glide pitch, the autopilot
    # applies nose-down when diving and nose-up when climbing), depth_min, depth_max (m, the
    # band of the dive/climb cycles), surface (1 = climb to and stay at the surface,
    # 0 = dive/climb cycles).
    'glider_reference': (('yaw', 'rad'), ('pitch_abs', 'rad'), ('depth_min', 'm'),
                         ('depth_max', 'm'), ('surface', '1')),
    # position = aborted (1 = the autopilot has aborted the mission to the surface, latched;
    # 0 = flying the guidance's references).
    'glider_autopilot_status': (('aborted', '1'),),
    # velocity = propeller shaft speed n (rad/s), > 0 forward thrust.
    'usv_thrusters': (('port_propeller', 'rad/s'), ('starboard_propeller', 'rad/s')),
    # position = surge speed reference (m/s), yaw reference (rad, ENU).
    'usv_reference': (('surge', 'm/s'), ('yaw', 'rad')),
}

# Node names of the graph (one Node per module; see glider_msgs_py.node_set for the classes).
CLOCK = 'clock'
RECORDER = 'recorder'
GLIDER_PLANT = 'glider_plant'
IMU = 'imu_sensor'
PRESSURE = 'pressure_sensor'
GPS = 'gps_sensor'
DVL = 'dvl_sensor'
DEAD_RECKONING = 'dead_reckoning'
GUIDANCE = 'guidance'
AUTOPILOT = 'autopilot'
USV_PLANT = 'usv_plant'
USV_NAV = 'usv_navigation'
ACOUSTIC = 'acoustic_positioning'
TARGET_ESTIMATOR = 'target_estimator'
CB_TRACKER = 'cb_tracker'
USV_AUTOPILOT = 'usv_autopilot'
REPLAY = 'replay'                    # re-publishes a recorded bag (scripts/replay.py)
FOXGLOVE_BRIDGE = 'foxglove_bridge'  # live view, forwards every topic to Foxglove

_T = TopicSpec
_REGISTRY: tuple[TopicSpec, ...] = (
    # --- runtime -------------------------------------------------------------------------
    _T('clock', '/clock', 'rosgraph_msgs/msg/Clock', '', 'clock', None, CLOCK, ('*',),
       'Sim time, advanced in lockstep by the clock owner (one message per tick).',
       lockstep=False),
    _T('announce', '/lockstep/announce', 'diagnostic_msgs/msg/DiagnosticStatus', '', 'latched',
       None, '*', (CLOCK, RECORDER, '*'),
       'Each lockstep node: its outputs with periods, its inputs, and how many readers each '
       'output has matched. The clock starts when every expected node is ready.',
       lockstep=False),
    _T('diagnostics', '/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', '', 'events', None,
       '*', (RECORDER,),
       'Node state, rejected or clipped inputs, mission state machine, DR error at each fix, '
       'lockstep stalls.', lockstep=False),
    _T('recorder_progress', '/recorder/progress', 'std_msgs/msg/Header', '', 'lockstep', 1.0,
       RECORDER, (CLOCK,),
       'Stamp t: every lockstep message stamped <= t is in the bag (flow control of the run).',
       rate_param='progress_rate_hz'),
    # --- glider plant (truth) ------------------------------------------------------------
    _T('glider_truth_odom', '/glider/truth/odom', 'nav_msgs/msg/Odometry', MAP, 'lockstep', 10.0,
       GLIDER_PLANT, (IMU, PRESSURE, GPS, DVL, ACOUSTIC, DEAD_RECKONING, RECORDER),
       'True pose of the glider CB (ENU, z up: z = -depth) and true body velocity over ground '
       '(FLU, child frame). dead_reckoning reads it only with method truth/oracle.',
       child_frame_id=GLIDER_BASE, rate_param='odom_rate_hz'),
    _T('glider_truth_accel', '/glider/truth/accel', 'geometry_msgs/msg/AccelStamped', GLIDER_BASE,
       'lockstep', 10.0, GLIDER_PLANT, (IMU, RECORDER),
       'True inertial acceleration of the CB (m/s^2, without gravity) and angular '
       'acceleration, both in body FLU: what the IMU model turns into specific force.',
       rate_param='odom_rate_hz'),
    _T('glider_truth_current', '/glider/truth/current', 'geometry_msgs/msg/Vector3Stamped', MAP,
       'lockstep', 1.0, GLIDER_PLANT, (DVL, DEAD_RECKONING, RECORDER),
       'True ocean current at the glider (m/s, ENU). Never used by the navigation, except the '
       'oracle observer.', rate_param='current_rate_hz'),
    _T('glider_actuator_state', '/glider/actuators/state', 'sensor_msgs/msg/JointState', GLIDER_BASE,
       'lockstep', 10.0, GLIDER_PLANT, (DEAD_RECKONING, AUTOPILOT, RECORDER),
       'Measured actuator positions and rates (see JOINT_NAMES["glider_actuators"]).',
       rate_param='odom_rate_hz', extra={'joints': 'glider_actuators'}),
    _T('glider_actuator_command', '/glider/actuators/command', 'sensor_msgs/msg/JointState',
       GLIDER_BASE, 'lockstep', 2.0, AUTOPILOT, (GLIDER_PLANT, RECORDER),
       'Actuator setpoints (positions, JOINT_NAMES["glider_actuators"]); the plant applies the '
       'latest one stamped before its tick, through rate limits and saturation.',
       rate_param='rate_hz', extra={'joints': 'glider_actuators'}),
    _T('glider_autopilot_status', '/glider/autopilot/status', 'sensor_msgs/msg/JointState',
       GLIDER_BASE, 'lockstep', 2.0, AUTOPILOT, (GUIDANCE, RECORDER),
       'Autopilot state (JOINT_NAMES["glider_autopilot_status"]): aborted = 1 once it has '
       'aborted the mission to the surface (a lost sensor; the reason is on /diagnostics). The '
       'guidance reads the one stamped before its tick and ends the mission (ABORTED).',
       rate_param='rate_hz', extra={'joints': 'glider_autopilot_status'}),
    # --- glider sensors ------------------------------------------------------------------
    _T('glider_imu', '/glider/imu', 'sensor_msgs/msg/Imu', GLIDER_BASE, 'lockstep', 10.0, IMU,
       (DEAD_RECKONING, AUTOPILOT, RECORDER),
       'IMU + AHRS (Table 3.1): orientation (ENU/FLU), angular rate and specific force (FLU) '
       'with bias instability, white noise and random walk; covariances filled in. A gap (no '
       'sample) is sent as zeros with element 0 of all three covariances = -1 '
       '(glider_msgs_py.sensor_validity).',
       rate_param='rate_hz'),
    _T('glider_pressure', '/glider/pressure', 'sensor_msgs/msg/FluidPressure', GLIDER_BASE,
       'lockstep', 2.0, PRESSURE, (DEAD_RECKONING, AUTOPILOT, RECORDER),
       'Absolute pressure (Pa) of the depth transducer, with noise and resolution.',
       rate_param='rate_hz'),
    _T('glider_gps', '/glider/gps/fix', 'sensor_msgs/msg/NavSatFix', GLIDER_BASE, 'lockstep', 1.0,
       GPS, (DEAD_RECKONING, GUIDANCE, RECORDER),
       'WGS84 fix around the mission datum while at the surface after the time to fix; '
       'status NO_FIX with NaN latitude/longitude/altitude (no position) while submerged or '
       'before the fix.', rate_param='rate_hz'),
    _T('glider_dvl', '/glider/dvl/twist', 'geometry_msgs/msg/TwistWithCovarianceStamped',
       GLIDER_BASE, 'lockstep', 5.0, DVL, (RECORDER,),
       'Water-relative velocity (FLU, Table 3.2), optional: the training reference of the '
       'learned observers, never an input of the navigation.', rate_param='rate_hz'),
    # --- glider GNC ----------------------------------------------------------------------
    _T('glider_nav_odom', '/glider/nav/odom', 'nav_msgs/msg/Odometry', MAP, 'lockstep', 2.0,
       DEAD_RECKONING, (GUIDANCE, RECORDER),
       'Navigation estimate (dead reckoning; GPS at the surface): position ENU with covariance '
       'growing while submerged, orientation from the AHRS, estimated velocity (FLU).',
       child_frame_id=GLIDER_BASE, rate_param='rate_hz'),
    _T('glider_nav_current', '/glider/nav/current', 'geometry_msgs/msg/Vector3Stamped', MAP,
       'lockstep', 1.0, DEAD_RECKONING, (RECORDER,),
       'Depth-averaged current estimated from DR-vs-GPS drift at the surfacings (m/s, ENU).',
       rate_param='current_rate_hz'),
    _T('glider_reference', '/glider/guidance/reference', 'sensor_msgs/msg/JointState', MAP,
       'lockstep', 1.0, GUIDANCE, (AUTOPILOT, RECORDER),
       'Guidance -> autopilot: LOS/ILOS yaw reference, glide pitch magnitude, depth band, '
       'surface request (JOINT_NAMES["glider_reference"]).', rate_param='rate_hz',
       extra={'joints': 'glider_reference'}),
    _T('glider_cross_track', '/glider/guidance/cross_track', 'geometry_msgs/msg/PointStamped',
       GLIDER_PATH_FRAME, 'lockstep', 1.0, GUIDANCE, (RECORDER,),
       'Position of the navigation estimate in the path frame of the active leg (x along the '
       'path from the previous waypoint, y to the left, z = waypoint index). Thesis y_e = -y.',
       rate_param='rate_hz'),
    _T('glider_path', '/glider/guidance/path', 'nav_msgs/msg/Path', MAP, 'latched', None,
       GUIDANCE, (RECORDER,),
       'The active waypoint list (ENU positions), re-published when replaced.', lockstep=False),
    _T('glider_set_path', '/glider/guidance/set_path', 'nav_msgs/msg/Path', MAP, 'latched', None,
       '*', (GUIDANCE,),
       'Replace the waypoint list while running (applied at the next guidance tick).',
       lockstep=False),
    # --- USV -----------------------------------------------------------------------------
    _T('usv_truth_odom', '/usv/truth/odom', 'nav_msgs/msg/Odometry', MAP, 'lockstep', 10.0,
       USV_PLANT, (USV_NAV, ACOUSTIC, RECORDER),
       'True pose and body velocity over ground of the Otter USV.',
       child_frame_id=USV_BASE, rate_param='odom_rate_hz'),
    _T('usv_thruster_state', '/usv/thrusters/state', 'sensor_msgs/msg/JointState', USV_BASE,
       'lockstep', 10.0, USV_PLANT, (RECORDER,),
       'Actual propeller shaft speeds (velocity, rad/s) and thrusts (effort, N).',
       rate_param='odom_rate_hz', extra={'joints': 'usv_thrusters'}),
    _T('usv_thruster_command', '/usv/thrusters/command', 'sensor_msgs/msg/JointState', USV_BASE,
       'lockstep', 10.0, USV_AUTOPILOT, (USV_PLANT, RECORDER),
       'Commanded propeller shaft speeds (velocity, rad/s).', rate_param='rate_hz',
       extra={'joints': 'usv_thrusters'}),
    _T('usv_gps', '/usv/gps/fix', 'sensor_msgs/msg/NavSatFix', USV_BASE, 'lockstep', 1.0, USV_NAV,
       (RECORDER,), "The USV's own GNSS fix (always at the surface).", rate_param='gps_rate_hz'),
    _T('usv_nav_odom', '/usv/nav/odom', 'nav_msgs/msg/Odometry', MAP, 'lockstep', 10.0, USV_NAV,
       (ACOUSTIC, CB_TRACKER, USV_AUTOPILOT, RECORDER),
       "The USV's own navigation (GNSS + compass + IMU emulation: truth with noise).",
       child_frame_id=USV_BASE, rate_param='rate_hz'),
    _T('usv_acoustic_relative', '/usv/acoustic/relative', 'geometry_msgs/msg/PoseWithCovarianceStamped',
       USV_BASE, 'lockstep', 0.5, ACOUSTIC, (RECORDER,),
       'Short-baseline fix of the glider relative to the USV (FLU position from range, bearing '
       'and depth; covariance from their noise). covariance[0] = -1: no fix (dropout/out of '
       'range).', rate_param='rate_hz'),
    _T('usv_acoustic_fix', '/usv/acoustic/fix', 'geometry_msgs/msg/PoseWithCovarianceStamped', MAP,
       'lockstep', 0.5, ACOUSTIC, (TARGET_ESTIMATOR, RECORDER),
       'The same fix in map (with the USV navigation). covariance[0] = -1: no fix.',
       rate_param='rate_hz'),
    _T('usv_target', '/usv/tracker/target', 'nav_msgs/msg/Odometry', MAP, 'lockstep', 2.0,
       TARGET_ESTIMATOR, (CB_TRACKER, RECORDER),
       'Kalman estimate of the glider horizontal position and velocity from the acoustic fixes: '
       'orientation = course over ground, twist = [speed, 0, 0] in the course-aligned child '
       'frame, z = -depth of the last fix. pose covariance[0] = -1: no track yet.',
       child_frame_id='glider/estimate', rate_param='rate_hz'),
    _T('usv_reference', '/usv/tracker/reference', 'sensor_msgs/msg/JointState', MAP, 'lockstep',
       2.0, CB_TRACKER, (USV_AUTOPILOT, RECORDER),
       'Constant-bearing guidance -> USV autopilot: surge and yaw references '
       '(JOINT_NAMES["usv_reference"]); surge 0 = drift with the propellers stopped.',
       rate_param='rate_hz',
       extra={'joints': 'usv_reference'}),
)

TOPICS: dict[str, TopicSpec] = {t.key: t for t in _REGISTRY}
BY_NAME: dict[str, TopicSpec] = {t.name: t for t in _REGISTRY}

if len(TOPICS) != len(_REGISTRY) or len(BY_NAME) != len(_REGISTRY):
    raise RuntimeError('duplicate topic key or name in the registry')


def topic(key: str) -> TopicSpec:
    """The registry entry with this key (a KeyError names the known keys)."""
    try:
        return TOPICS[key]
    except KeyError:
        raise KeyError(f'unknown topic key {key!r}; known: {sorted(TOPICS)}') from None


def joint_names(key: str) -> list[str]:
    """Entry names of a JointState topic (by topic key or JOINT_NAMES key)."""
    spec = TOPICS.get(key)
    group = spec.extra['joints'] if spec is not None else key
    return [n for n, _ in JOINT_NAMES[group]]


def message_class(msg_type: str):
    """The rosidl Python class of 'pkg/msg/Name' (imported on demand)."""
    import importlib

    pkg, _, name = msg_type.split('/')
    return getattr(importlib.import_module(f'{pkg}.msg'), name)
