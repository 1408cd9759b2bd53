<!-- The learner node with every parameter as a launch argument: included by magni_learn.launch
     and sim_learn.launch with pass_all_args, which declare every argument used here. An empty
     argument leaves the parameter at config/learner.yaml's value (or the named config's).
     The learner fields (qrecover/config/learner_fields.hpp) are written out from their table, here
     and in the two launch files, by tests/ros/launch_fields.py (roslaunch cannot loop over a
     table, and `name:=value` on the command line is how users set them): after a change to the
     table, build the CMake target qrecover_launch_fields; ros.launch_arguments fails until
     then. -->
<launch>
  <node pkg="qrecover_magni" type="qrecover_magni_node" name="qrecover_magni_node"
        output="screen" required="true">
    <rosparam command="load" file="$(find qrecover_magni)/config/learner.yaml"/>
    <param name="config" type="str" value="$(arg config)" unless="$(eval arg('config') == '')"/>
    <param name="mode" type="str" value="$(arg mode)" unless="$(eval arg('mode') == '')"/>
    <param name="episodes" value="$(arg episodes)" unless="$(eval arg('episodes') == '')"/>
    <param name="eval_every" value="$(arg eval_every)" unless="$(eval arg('eval_every') == '')"/>
    <param name="stop_when_passed" value="$(arg stop_when_passed)" unless="$(eval arg('stop_when_passed') == '')"/>
    <param name="episode_length_m" value="$(arg episode_length_m)" unless="$(eval arg('episode_length_m') == '')"/>
    <param name="max_steps" value="$(arg max_steps)" unless="$(eval arg('max_steps') == '')"/>
    <param name="pass_window_m" value="$(arg pass_window_m)" unless="$(eval arg('pass_window_m') == '')"/>
    <param name="pass_tolerance_m" value="$(arg pass_tolerance_m)" unless="$(eval arg('pass_tolerance_m') == '')"/>
    <param name="control_period_s" value="$(arg control_period_s)" unless="$(eval arg('control_period_s') == '')"/>
    <param name="route" type="str" value="$(arg route)" unless="$(eval arg('route') == '')"/>
    <param name="path_topic" type="str" value="$(arg path_topic)" unless="$(eval arg('path_topic') == '')"/>
    <param name="path_corner_radius_m" value="$(arg path_corner_radius_m)" unless="$(eval arg('path_corner_radius_m') == '')"/>
    <param name="laps" value="$(arg laps)" unless="$(eval arg('laps') == '')"/>
    <!-- learner fields: generated from the table of learner fields (launch_fields.py) -->
    <param name="bin_edges_deg" value="$(arg bin_edges_deg)" unless="$(eval arg('bin_edges_deg') == '')"/>
    <param name="actions_deg_s" value="$(arg actions_deg_s)" unless="$(eval arg('actions_deg_s') == '')"/>
    <param name="speed" value="$(arg speed)" unless="$(eval arg('speed') == '')"/>
    <param name="explorer" type="str" value="$(arg explorer)" unless="$(eval arg('explorer') == '')"/>
    <param name="epsilon_start" value="$(arg epsilon_start)" unless="$(eval arg('epsilon_start') == '')"/>
    <param name="epsilon_decay" value="$(arg epsilon_decay)" unless="$(eval arg('epsilon_decay') == '')"/>
    <param name="epsilon_min" value="$(arg epsilon_min)" unless="$(eval arg('epsilon_min') == '')"/>
    <param name="count_bonus" value="$(arg count_bonus)" unless="$(eval arg('count_bonus') == '')"/>
    <param name="initial_value" value="$(arg initial_value)" unless="$(eval arg('initial_value') == '')"/>
    <param name="rate" type="str" value="$(arg rate)" unless="$(eval arg('rate') == '')"/>
    <param name="alpha" value="$(arg alpha)" unless="$(eval arg('alpha') == '')"/>
    <param name="alpha_start" value="$(arg alpha_start)" unless="$(eval arg('alpha_start') == '')"/>
    <param name="alpha_end" value="$(arg alpha_end)" unless="$(eval arg('alpha_end') == '')"/>
    <param name="alpha_step" value="$(arg alpha_step)" unless="$(eval arg('alpha_step') == '')"/>
    <param name="alpha_every" value="$(arg alpha_every)" unless="$(eval arg('alpha_every') == '')"/>
    <param name="omega" value="$(arg omega)" unless="$(eval arg('omega') == '')"/>
    <param name="alpha_min" value="$(arg alpha_min)" unless="$(eval arg('alpha_min') == '')"/>
    <param name="gamma" value="$(arg gamma)" unless="$(eval arg('gamma') == '')"/>
    <param name="lookahead_m" value="$(arg lookahead_m)" unless="$(eval arg('lookahead_m') == '')"/>
    <param name="reward" type="str" value="$(arg reward)" unless="$(eval arg('reward') == '')"/>
    <param name="reward_scale_deg" value="$(arg reward_scale_deg)" unless="$(eval arg('reward_scale_deg') == '')"/>
    <param name="recovery_enabled" value="$(arg recovery_enabled)" unless="$(eval arg('recovery_enabled') == '')"/>
    <param name="recovery_steps" value="$(arg recovery_steps)" unless="$(eval arg('recovery_steps') == '')"/>
    <param name="lane_half_width_m" value="$(arg lane_half_width_m)" unless="$(eval arg('lane_half_width_m') == '')"/>
    <param name="lane_learn_refusals" value="$(arg lane_learn_refusals)" unless="$(eval arg('lane_learn_refusals') == '')"/>
    <param name="state" type="str" value="$(arg state)" unless="$(eval arg('state') == '')"/>
    <param name="latency_s" value="$(arg latency_s)" unless="$(eval arg('latency_s') == '')"/>
    <param name="predict_state" value="$(arg predict_state)" unless="$(eval arg('predict_state') == '')"/>
    <param name="delay_reward" value="$(arg delay_reward)" unless="$(eval arg('delay_reward') == '')"/>
    <param name="linear_accel_m_s2" value="$(arg linear_accel_m_s2)" unless="$(eval arg('linear_accel_m_s2') == '')"/>
    <param name="angular_accel_deg_s2" value="$(arg angular_accel_deg_s2)" unless="$(eval arg('angular_accel_deg_s2') == '')"/>
    <param name="exploit_tried_only" value="$(arg exploit_tried_only)" unless="$(eval arg('exploit_tried_only') == '')"/>
    <param name="greedy_after_passes" value="$(arg greedy_after_passes)" unless="$(eval arg('greedy_after_passes') == '')"/>
    <param name="restore_best" value="$(arg restore_best)" unless="$(eval arg('restore_best') == '')"/>
    <param name="trim_gain" value="$(arg trim_gain)" unless="$(eval arg('trim_gain') == '')"/>
    <param name="trim_window_deg" value="$(arg trim_window_deg)" unless="$(eval arg('trim_window_deg') == '')"/>
    <param name="trim_limit_deg_s" value="$(arg trim_limit_deg_s)" unless="$(eval arg('trim_limit_deg_s') == '')"/>
    <param name="detect_change" type="str" value="$(arg detect_change)" unless="$(eval arg('detect_change') == '')"/>
    <param name="change_window_steps" value="$(arg change_window_steps)" unless="$(eval arg('change_window_steps') == '')"/>
    <param name="change_threshold" value="$(arg change_threshold)" unless="$(eval arg('change_threshold') == '')"/>
    <param name="reopen_keep_visits" value="$(arg reopen_keep_visits)" unless="$(eval arg('reopen_keep_visits') == '')"/>
    <param name="reopen_keep_values" value="$(arg reopen_keep_values)" unless="$(eval arg('reopen_keep_values') == '')"/>
    <!-- end of learner fields -->
    <param name="seed" value="$(arg seed)" unless="$(eval arg('seed') == '')"/>
    <param name="qtable_path" type="str" value="$(arg qtable_path)" unless="$(eval arg('qtable_path') == '')"/>
    <param name="force_new" value="$(arg force_new)" unless="$(eval arg('force_new') == '')"/>
    <param name="use_other_speed" value="$(arg use_other_speed)" unless="$(eval arg('use_other_speed') == '')"/>
    <param name="trajectory_csv" type="str" value="$(arg trajectory_csv)" unless="$(eval arg('trajectory_csv') == '')"/>
    <param name="exit_status_file" type="str" value="$(arg exit_status_file)" unless="$(eval arg('exit_status_file') == '')"/>
    <param name="stale_timeout_s" value="$(arg stale_timeout_s)" unless="$(eval arg('stale_timeout_s') == '')"/>
    <param name="max_linear_m_s" value="$(arg max_linear_m_s)" unless="$(eval arg('max_linear_m_s') == '')"/>
    <param name="max_angular_rad_s" value="$(arg max_angular_rad_s)" unless="$(eval arg('max_angular_rad_s') == '')"/>
    <param name="handicap_bias_deg_s" value="$(arg handicap_bias_deg_s)" unless="$(eval arg('handicap_bias_deg_s') == '')"/>
    <param name="handicap_motor_ratio" value="$(arg handicap_motor_ratio)" unless="$(eval arg('handicap_motor_ratio') == '')"/>
    <param name="wheel_separation_m" value="$(arg wheel_separation_m)" unless="$(eval arg('wheel_separation_m') == '')"/>
    <param name="odom_frame" type="str" value="$(arg odom_frame)" unless="$(eval arg('odom_frame') == '')"/>
    <param name="odometry_frame" type="str" value="$(arg odometry_frame)" unless="$(eval arg('odometry_frame') == '')"/>
    <param name="localization_timeout_s" value="$(arg localization_timeout_s)" unless="$(eval arg('localization_timeout_s') == '')"/>
    <param name="localization_blend_s" value="$(arg localization_blend_s)" unless="$(eval arg('localization_blend_s') == '')"/>
    <param name="base_frame" type="str" value="$(arg base_frame)" unless="$(eval arg('base_frame') == '')"/>
    <param name="odom_topic" type="str" value="$(arg odom_topic)" unless="$(eval arg('odom_topic') == '')"/>
    <param name="cmd_vel_topic" type="str" value="$(arg cmd_vel_topic)" unless="$(eval arg('cmd_vel_topic') == '')"/>
    <param name="use_tf" value="$(arg use_tf)" unless="$(eval arg('use_tf') == '')"/>
    <param name="use_odom" value="$(arg use_odom)" unless="$(eval arg('use_odom') == '')"/>
    <param name="episode_reset" type="str" value="$(arg episode_reset)" unless="$(eval arg('episode_reset') == '')"/>
    <param name="reset_service" type="str" value="$(arg reset_service)" unless="$(eval arg('reset_service') == '')"/>
    <param name="path_x" value="$(arg path_x)" unless="$(eval arg('path_x') == '')"/>
    <param name="path_y" value="$(arg path_y)" unless="$(eval arg('path_y') == '')"/>
    <param name="path_heading_deg" value="$(arg path_heading_deg)" unless="$(eval arg('path_heading_deg') == '')"/>
    <param name="shuttle_turn_rate_rad_s" value="$(arg shuttle_turn_rate_rad_s)" unless="$(eval arg('shuttle_turn_rate_rad_s') == '')"/>
  </node>
</launch>
