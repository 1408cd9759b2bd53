<!-- The learner on a real Magni (its motor node already running: magni_bringup base.launch).
     Clear floor, e-stop in reach, slow speed first. See docs/magni.md.
     roslaunch qrecover_magni magni_learn.launch episode_reset:=operator handicap_bias_deg_s:=-10
     Every parameter of qrecover_magni_node is an argument; empty means config/learner.yaml's
     value. Lists as text: bin_edges_deg:='[-5, 5]'. -->
<launch>
  <arg name="config" default="best"/>
  <!-- learner (empty: the named config's value) -->
  <!-- learner fields: generated from the table of learner fields (launch_fields.py) -->
  <arg name="bin_edges_deg" default=""/>
  <arg name="actions_deg_s" default=""/>
  <arg name="speed" default=""/>
  <arg name="explorer" default=""/>
  <arg name="epsilon_start" default=""/>
  <arg name="epsilon_decay" default=""/>
  <arg name="epsilon_min" default=""/>
  <arg name="count_bonus" default=""/>
  <arg name="initial_value" default=""/>
  <arg name="rate" default=""/>
  <arg name="alpha" default=""/>
  <arg name="alpha_start" default=""/>
  <arg name="alpha_end" default=""/>
  <arg name="alpha_step" default=""/>
  <arg name="alpha_every" default=""/>
  <arg name="omega" default=""/>
  <arg name="alpha_min" default=""/>
  <arg name="gamma" default=""/>
  <arg name="lookahead_m" default=""/>
  <arg name="reward" default=""/>
  <arg name="reward_scale_deg" default=""/>
  <arg name="recovery_enabled" default=""/>
  <arg name="recovery_steps" default=""/>
  <arg name="lane_half_width_m" default=""/>
  <arg name="lane_learn_refusals" default=""/>
  <arg name="state" default=""/>
  <arg name="latency_s" default=""/>
  <arg name="predict_state" default=""/>
  <arg name="delay_reward" default=""/>
  <arg name="linear_accel_m_s2" default=""/>
  <arg name="angular_accel_deg_s2" default=""/>
  <arg name="exploit_tried_only" default=""/>
  <arg name="greedy_after_passes" default=""/>
  <arg name="restore_best" default=""/>
  <arg name="trim_gain" default=""/>
  <arg name="trim_window_deg" default=""/>
  <arg name="trim_limit_deg_s" default=""/>
  <arg name="detect_change" default=""/>
  <arg name="change_window_steps" default=""/>
  <arg name="change_threshold" default=""/>
  <arg name="reopen_keep_visits" default=""/>
  <arg name="reopen_keep_values" default=""/>
  <!-- end of learner fields -->
  <!-- session -->
  <arg name="mode" default=""/>
  <arg name="episodes" default="10"/>
  <arg name="eval_every" default=""/>
  <arg name="stop_when_passed" default=""/>
  <arg name="episode_length_m" default=""/>
  <arg name="max_steps" default=""/>
  <arg name="pass_window_m" default=""/>
  <arg name="pass_tolerance_m" default=""/>
  <arg name="control_period_s" default=""/>
  <!-- a route instead of the line (docs/routes.md): a name or file, or a nav_msgs/Path topic -->
  <arg name="route" default=""/>
  <arg name="path_topic" default=""/>
  <arg name="path_corner_radius_m" default=""/>
  <arg name="laps" default=""/>
  <arg name="seed" default=""/>
  <!-- files -->
  <arg name="qtable_path" default="$(env HOME)/.ros/qrecover_magni.qtable"/>
  <arg name="force_new" default=""/>
  <arg name="use_other_speed" default=""/>
  <arg name="trajectory_csv" default=""/>
  <!-- the learner writes its exit status here (roslaunch returns 0 whatever it returns) -->
  <arg name="exit_status_file" default=""/>
  <!-- safety and the robot -->
  <arg name="stale_timeout_s" default=""/>
  <arg name="max_linear_m_s" default=""/>
  <arg name="max_angular_rad_s" default=""/>
  <arg name="odom_frame" default=""/>
  <!-- a localizer's frame as odom_frame (map): the odometry's frame, and the correction's age and blend -->
  <arg name="odometry_frame" default=""/>
  <arg name="localization_timeout_s" default=""/>
  <arg name="localization_blend_s" default=""/>
  <arg name="base_frame" default=""/>
  <arg name="odom_topic" default=""/>
  <arg name="cmd_vel_topic" default=""/>
  <arg name="use_tf" default=""/>
  <arg name="use_odom" default=""/>
  <!-- software handicap -->
  <arg name="handicap_bias_deg_s" default=""/>
  <arg name="handicap_motor_ratio" default=""/>
  <arg name="wheel_separation_m" default=""/>
  <!-- episode reset -->
  <arg name="episode_reset" default="operator"/>
  <arg name="reset_service" default=""/>
  <arg name="path_x" default=""/>
  <arg name="path_y" default=""/>
  <arg name="path_heading_deg" default=""/>
  <arg name="shuttle_turn_rate_rad_s" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag_prefix" default="qrecover_magni"/>  <!-- relative: under ROS_HOME (~/.ros) -->

  <include file="$(find qrecover_magni)/launch/learner_node.launch.xml" pass_all_args="true"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find qrecover_magni)/rviz/qrecover.rviz"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o $(arg bag_prefix) -e '/odom|/cmd_vel|/tf|/tf_static|/qrecover/.*'"/>
</launch>
