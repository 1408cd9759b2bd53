<!-- The learner on a real Magni (its motor node already running: magni_bringup base.launch).
     Clear floor, e-stop in reach, slow speed first. See docs/magni.md.
     roslaunch qrecover_magni magni_learn.launch episode_reset:=operator handicap_bias_deg_s:=-10
     rosservice call /qrecover_magni_node/start_episode   (operator reset: once per episode) -->
<launch>
  <arg name="config" default="optimized"/>
  <arg name="episode_reset" default="operator"/>  <!-- operator | shuttle -->
  <arg name="episodes" default="10"/>
  <arg name="eval_every" default="2"/>
  <arg name="speed" default="0.2"/>
  <arg name="episode_length_m" default="4.0"/>
  <arg name="handicap_bias_deg_s" default="0.0"/>
  <arg name="handicap_motor_ratio" default="1.0"/>
  <arg name="qtable_path" default="$(env HOME)/.ros/qrecover_magni.qtable"/>
  <arg name="trajectory_csv" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag_prefix" default="qrecover_magni"/>

  <node pkg="qrecover_magni" type="qrecover_magni_node" name="qrecover_magni_node"
        output="screen" required="true">
    <rosparam command="load" file="$(find qrecover_magni)/config/learner.yaml"/>
    <param name="config" value="$(arg config)"/>
    <param name="episode_reset" value="$(arg episode_reset)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="eval_every" value="$(arg eval_every)"/>
    <param name="speed" value="$(arg speed)"/>
    <param name="episode_length_m" value="$(arg episode_length_m)"/>
    <param name="handicap_bias_deg_s" value="$(arg handicap_bias_deg_s)"/>
    <param name="handicap_motor_ratio" value="$(arg handicap_motor_ratio)"/>
    <param name="qtable_path" value="$(arg qtable_path)"/>
    <param name="trajectory_csv" value="$(arg trajectory_csv)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find qrecover_magni)/rviz/qrecover.rviz"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o $(arg bag_prefix) -e '/odom|/cmd_vel|/tf|/tf_static|/qrecover/.*'"/>
</launch>
