# The built-in default mission (scripts/run_mission.py without --config runs exactly this).
# Every key the mission schema knows is listed here with its meaning and unit.
seed: 1                      # seeds every node's random generator (same seed -> same run)
duration_s: 9600.0           # sim time of the run (s); the clock ends on the next complete tick
step_s: 0.1                  # lockstep tick (s); every node rate must be a whole number of ticks
datum:                       # WGS84 origin of the local NED frame (GPS fixes, waypoints)
  lat: 59.9                  # deg, -90..90
  lon: 10.7                  # deg, -180..180
current:                     # ocean current, inertial frame
  type: constant             # constant | profile | tidal | random | none
  speed_mps: 0.2             # m/s
  direction_deg: 90.0        # the direction the current flows TOWARDS, clockwise from north
glider:
  start:                     # initial state (local NED)
    north_m: 0.0
    east_m: 0.0
    depth_m: 0.0             # m, positive down (0: starts at the surface)
    heading_deg: 0.0         # compass heading, clockwise from north
  waypoints:                 # [north_m, east_m]; the path runs from each to the next
    - [0.0, 0.0]
    - [1500.0, 0.0]
    - [1500.0, 1500.0]
  guidance:
    law: ilos                # ilos | los
    lookahead_m: 15.0        # LOS look-ahead distance Lambda (m), eq. 4.6
    ki: 0.05                 # ILOS integral gain k_i, eq. 4.8
    acceptance_radius_m: 50.0  # circle of acceptance R (m), eq. 4.10
    pitch_deg: 25.0          # glide pitch magnitude (deg)
    first_dive_max_s: 300.0  # a short first dive (s, 0 = as the others): its fix gives the first current estimate
    max_submerged_s: 1200.0  # surface for a GPS fix after this long submerged (s, 0 = only at waypoints)
    dive_growth: 1.0         # dive k may last first_dive_max_s * growth^(k-1), at most max_submerged_s
  navigation:
    method: rnn              # rnn | slocum | truth | oracle
    model: ''                # LSTM model file ('' = the model shipped with glider_gnc)
    current_model: auto      # auto (trend once the dives reject a steady current) | constant | trend (+ rate: tides)
  depth_band_m: [5.0, 60.0]  # dive/climb cycles between these depths (m)
  dvl: false                 # publish the DVL reference velocity (training data)
usv:
  enabled: true
  start:
    north_m: -50.0
    east_m: 50.0
    heading_deg: 0.0
  mode: intercept            # intercept | standoff
  standoff_radius_m: 150.0   # stand-off mode: stay within this range of the glider (m)
