<!-- The latency probe on a real Magni (its motor node already running: magni_bringup base.launch).
     It turns the robot on the spot, both ways: clear floor, e-stop in reach. See docs/magni.md.
     roslaunch qrecover_magni latency_probe.launch floor_is_clear:=true
     Every parameter of qrecover_latency_probe is an argument; empty means the node's default. -->
<launch>
  <arg name="floor_is_clear" default="false"/>
  <arg name="steps" default=""/>
  <arg name="max_steps" default=""/>
  <arg name="target_interval_s" default=""/>
  <arg name="turn_rate_rad_s" default=""/>
  <arg name="settle_s" default=""/>
  <arg name="hold_s" default=""/>
  <arg name="odom_topic" default=""/>
  <arg name="cmd_vel_topic" default=""/>
  <arg name="stale_timeout_s" default=""/>
  <arg name="start_timeout_s" default=""/>

  <node pkg="qrecover_magni" type="qrecover_latency_probe" name="qrecover_latency_probe"
        output="screen" required="true">
    <param name="floor_is_clear" value="$(arg floor_is_clear)"/>
    <param name="steps" value="$(arg steps)" unless="$(eval arg('steps') == '')"/>
    <param name="max_steps" value="$(arg max_steps)" unless="$(eval arg('max_steps') == '')"/>
    <param name="target_interval_s" value="$(arg target_interval_s)" unless="$(eval arg('target_interval_s') == '')"/>
    <param name="turn_rate_rad_s" value="$(arg turn_rate_rad_s)" unless="$(eval arg('turn_rate_rad_s') == '')"/>
    <param name="settle_s" value="$(arg settle_s)" unless="$(eval arg('settle_s') == '')"/>
    <param name="hold_s" value="$(arg hold_s)" unless="$(eval arg('hold_s') == '')"/>
    <param name="odom_topic" type="str" value="$(arg odom_topic)" unless="$(eval arg('odom_topic') == '')"/>
    <param name="cmd_vel_topic" type="str" value="$(arg cmd_vel_topic)" unless="$(eval arg('cmd_vel_topic') == '')"/>
    <param name="stale_timeout_s" value="$(arg stale_timeout_s)" unless="$(eval arg('stale_timeout_s') == '')"/>
    <param name="start_timeout_s" value="$(arg start_timeout_s)" unless="$(eval arg('start_timeout_s') == '')"/>
  </node>
</launch>
