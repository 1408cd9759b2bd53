# Defaults of qrecover_fake_magni (the simulator's Magni as a ROS node; see docs/magni.md).
rate_hz: 50                # /odom and tf rate, and the physics step
time_scale: 1.0            # > 1 runs faster than real time (needs /use_sim_time true)
cmd_timeout_s: 0.25        # the Magni's: a command older than this is dropped
# The scenario fields (the damage, acceleration_limits, the damage after a change,
# random_start and its bounds) are docs/simulator.md's table: unset, each is the node's default
# (a healthy Magni: latency_s 0.2 and acceleration_limits on, what a learner not told them
# assumes). A damage change needs change_after_m, unset here: setting it schedules one.
# Start (the path is the line through it along its heading)
start_x: 0.0
start_y: 0.0
start_yaw_deg: 0.0
seed: 0
