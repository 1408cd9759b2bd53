# Defaults of qrecover_magni_node (every key is a private parameter; see docs/magni.md).
config: best               # a named learner configuration of the simulator: basic | optimized | best
# latency_s: measure it with qrecover_latency_probe; unset, best assumes 0.2 s
# linear_accel_m_s2, angular_accel_deg_s2: the base's limits; each unset, best assumes the Magni's (1.1, 286.5)
mode: train                # train | evaluate
episodes: 30               # training episodes (evaluations in evaluate mode), then exit 0
eval_every: 2              # a greedy evaluation after every N training episodes; 0: never
stop_when_passed: false    # exit at the first passing evaluation
# Unset here, as their defaults follow the path (docs/magni.md): episode_length_m (4.0; a
# route: its lap), max_steps (three times the decisions the episode needs: 300 for 4 m at
# 0.2 m/s), pass_window_m (3.0; a route: its length).
control_period_s: 0.2
speed: 0.2                 # m/s, the forward speed of every action
pass_tolerance_m: 0.05     # an evaluation passes when it reaches the end and, over the last
                           #   pass_window_m, |cross-track| stays below pass_tolerance_m
route: ""                  # a route name or file instead of the line (docs/routes.md)
path_topic: ""             # or a nav_msgs/Path topic to wait for and follow
path_corner_radius_m: 100.0  # the largest corner radius of path_topic's path; each corner takes
                             #   at most half of each neighbouring segment (0: turn in place)
laps: 1                    # laps of a closed route an evaluation drives
seed: 0
qtable_path: ""            # loaded at start when present; in train mode saved atomically after every episode (evaluations too), in evaluate mode only read
force_new: false           # true: keep an existing (e.g. damaged) qtable_path file as FILE.bak and start fresh
use_other_speed: false     # true: use a qtable_path file learnt at another speed (its turn rates at this one)
trajectory_csv: ""         # every step, in qrecover-sim's CSV columns

# Safety and the robot
stale_timeout_s: 0.25      # wall-clock age beyond which a pose is no pose (zero velocity)
max_linear_m_s: 1.0
max_angular_rad_s: 2.0
odom_frame: odom
base_frame: base_footprint
odom_topic: odom
cmd_vel_topic: cmd_vel
use_tf: true
use_odom: true

# Software handicap: "damage" a healthy robot for experiments
handicap_bias_deg_s: 0.0
handicap_motor_ratio: 1.0
wheel_separation_m: 0.33

# Episode reset: shuttle | service | operator
episode_reset: operator
reset_service: /qrecover_fake_magni/reset
path_x: 0.0                # the line of service-reset episodes
path_y: 0.0
path_heading_deg: 0.0
shuttle_turn_rate_rad_s: 0.6
