<!-- The fake Magni with every parameter as a launch argument (empty: config/fake_magni.yaml's
     value, or the node's default). sim_learn.launch includes it with pass_all_args, which passes
     every argument given on the command line, declared there or not: a fake Magni parameter is
     declared here only (tests/ros/launch_args_test.py checks them against the node). -->
<launch>
  <!-- the node -->
  <arg name="rate_hz" default=""/>
  <arg name="time_scale" default=""/>
  <arg name="cmd_timeout_s" default=""/>
  <arg name="odom_frame" default=""/>
  <arg name="base_frame" default=""/>
  <arg name="base_link_frame" default=""/>
  <arg name="publish_tf" default=""/>
  <arg name="seed" default=""/>
  <!-- the scenario fields (qrecover_sim/scenario.hpp; docs/simulator.md) -->
  <arg name="bias_deg_s" default=""/>
  <arg name="latency_s" default=""/>
  <arg name="motor_ratio" default=""/>
  <arg name="wheel_radius_scale" default=""/>
  <arg name="odom_yaw_drift_deg_per_m" default=""/>
  <arg name="turn_noise_deg_s" default=""/>
  <arg name="pose_noise_m" default=""/>
  <arg name="acceleration_limits" default=""/>
  <arg name="bias_after_deg_s" default=""/>
  <arg name="motor_ratio_after" default=""/>
  <arg name="random_start" default=""/>
  <arg name="start_lateral_m" default=""/>
  <arg name="start_yaw_spread_deg" default=""/>
  <!-- a damage change after this many metres driven, and the start pose -->
  <arg name="change_after_m" default=""/>
  <arg name="start_x" default=""/>
  <arg name="start_y" default=""/>
  <arg name="start_yaw_deg" default=""/>
  <!-- the route's start as the start, and the truth measured from the route -->
  <arg name="route" default=""/>
  <!-- a localizer's map -> odom correction on tf (its frame, and after how many metres it stops) -->
  <arg name="localization_hz" default=""/>
  <arg name="localization_noise_m" default=""/>
  <arg name="localization_yaw_noise_deg" default=""/>
  <arg name="localization_latency_s" default=""/>
  <arg name="map_frame" default=""/>
  <arg name="localization_stop_after_m" default=""/>
  <node pkg="qrecover_magni" type="qrecover_fake_magni" name="qrecover_fake_magni"
        output="screen" required="true">
    <rosparam command="load" file="$(find qrecover_magni)/config/fake_magni.yaml"/>
    <param name="rate_hz" value="$(arg rate_hz)" unless="$(eval arg('rate_hz') == '')"/>
    <param name="time_scale" value="$(arg time_scale)" unless="$(eval arg('time_scale') == '')"/>
    <param name="cmd_timeout_s" value="$(arg cmd_timeout_s)" unless="$(eval arg('cmd_timeout_s') == '')"/>
    <param name="acceleration_limits" value="$(arg acceleration_limits)" unless="$(eval arg('acceleration_limits') == '')"/>
    <param name="bias_deg_s" value="$(arg bias_deg_s)" unless="$(eval arg('bias_deg_s') == '')"/>
    <param name="motor_ratio" value="$(arg motor_ratio)" unless="$(eval arg('motor_ratio') == '')"/>
    <param name="wheel_radius_scale" value="$(arg wheel_radius_scale)" unless="$(eval arg('wheel_radius_scale') == '')"/>
    <param name="odom_yaw_drift_deg_per_m" value="$(arg odom_yaw_drift_deg_per_m)" unless="$(eval arg('odom_yaw_drift_deg_per_m') == '')"/>
    <param name="latency_s" value="$(arg latency_s)" unless="$(eval arg('latency_s') == '')"/>
    <param name="turn_noise_deg_s" value="$(arg turn_noise_deg_s)" unless="$(eval arg('turn_noise_deg_s') == '')"/>
    <param name="pose_noise_m" value="$(arg pose_noise_m)" unless="$(eval arg('pose_noise_m') == '')"/>
    <param name="change_after_m" value="$(arg change_after_m)" unless="$(eval arg('change_after_m') == '')"/>
    <param name="bias_after_deg_s" value="$(arg bias_after_deg_s)" unless="$(eval arg('bias_after_deg_s') == '')"/>
    <param name="motor_ratio_after" value="$(arg motor_ratio_after)" unless="$(eval arg('motor_ratio_after') == '')"/>
    <param name="start_x" value="$(arg start_x)" unless="$(eval arg('start_x') == '')"/>
    <param name="start_y" value="$(arg start_y)" unless="$(eval arg('start_y') == '')"/>
    <param name="start_yaw_deg" value="$(arg start_yaw_deg)" unless="$(eval arg('start_yaw_deg') == '')"/>
    <param name="route" type="str" value="$(arg route)" unless="$(eval arg('route') == '')"/>
    <param name="random_start" value="$(arg random_start)" unless="$(eval arg('random_start') == '')"/>
    <param name="start_lateral_m" value="$(arg start_lateral_m)" unless="$(eval arg('start_lateral_m') == '')"/>
    <param name="start_yaw_spread_deg" value="$(arg start_yaw_spread_deg)" unless="$(eval arg('start_yaw_spread_deg') == '')"/>
    <param name="seed" value="$(arg seed)" unless="$(eval arg('seed') == '')"/>
    <param name="odom_frame" type="str" value="$(arg odom_frame)" unless="$(eval arg('odom_frame') == '')"/>
    <param name="base_frame" type="str" value="$(arg base_frame)" unless="$(eval arg('base_frame') == '')"/>
    <param name="base_link_frame" type="str" value="$(arg base_link_frame)" unless="$(eval arg('base_link_frame') == '')"/>
    <param name="publish_tf" value="$(arg publish_tf)" unless="$(eval arg('publish_tf') == '')"/>
    <param name="localization_hz" value="$(arg localization_hz)" unless="$(eval arg('localization_hz') == '')"/>
    <param name="localization_noise_m" value="$(arg localization_noise_m)" unless="$(eval arg('localization_noise_m') == '')"/>
    <param name="localization_yaw_noise_deg" value="$(arg localization_yaw_noise_deg)" unless="$(eval arg('localization_yaw_noise_deg') == '')"/>
    <param name="localization_latency_s" value="$(arg localization_latency_s)" unless="$(eval arg('localization_latency_s') == '')"/>
    <param name="map_frame" type="str" value="$(arg map_frame)" unless="$(eval arg('map_frame') == '')"/>
    <param name="localization_stop_after_m" value="$(arg localization_stop_after_m)" unless="$(eval arg('localization_stop_after_m') == '')"/>
  </node>
</launch>
