# Defaults of qrecover_fake_magni (the simulator's Magni as a ROS node; see docs/magni.md).
rate_hz: 50                # /odom and tf rate, and the physics step
time_scale: 1.0            # > 1 runs faster than real time (needs /use_sim_time true)
cmd_timeout_s: 0.25        # the Magni's: a command older than this is dropped
acceleration_limits: false # ramp at the Magni's 1.1 m/s^2 and 5 rad/s^2
# Damage
bias_deg_s: 0.0
motor_ratio: 1.0
wheel_radius_scale: 1.0
odom_yaw_drift_deg_per_m: 0.0
latency_s: 0.0
turn_noise_deg_s: 0.0
pose_noise_m: 0.0
# A damage change (change_after_m, bias_after_deg_s, motor_ratio_after): unset here, since
# setting change_after_m schedules one; give them as launch arguments.
# Start (the path is the line through it along its heading)
start_x: 0.0
start_y: 0.0
start_yaw_deg: 0.0
random_start: false
start_lateral_m: 0.10
start_yaw_spread_deg: 10.0
seed: 0
