<!-- The fake Magni and the learner, on a simulated clock.
     roslaunch qrecover_magni sim_learn.launch bias_deg_s:=-10 time_scale:=5 rviz:=true -->
<launch>
  <arg name="config" default="optimized"/>
  <arg name="episodes" default="30"/>
  <arg name="eval_every" default="2"/>
  <arg name="bias_deg_s" default="-10.0"/>
  <arg name="motor_ratio" default="1.0"/>
  <arg name="latency_s" default="0.0"/>
  <arg name="time_scale" default="1.0"/>
  <arg name="seed" default="0"/>
  <arg name="qtable_path" default=""/>
  <arg name="trajectory_csv" default=""/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag_prefix" default="qrecover_sim"/>

  <param name="/use_sim_time" value="true"/>

  <node pkg="qrecover_magni" type="qrecover_fake_magni" name="qrecover_fake_magni"
        output="screen" required="true">
    <rosparam command="load" file="$(find qrecover_magni)/config/fake_magni.yaml"/>
    <param name="bias_deg_s" value="$(arg bias_deg_s)"/>
    <param name="motor_ratio" value="$(arg motor_ratio)"/>
    <param name="latency_s" value="$(arg latency_s)"/>
    <param name="time_scale" value="$(arg time_scale)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <node pkg="qrecover_magni" type="qrecover_magni_node" name="qrecover_magni_node"
        output="screen" required="true">
    <rosparam command="load" file="$(find qrecover_magni)/config/learner.yaml"/>
    <param name="config" value="$(arg config)"/>
    <param name="episodes" value="$(arg episodes)"/>
    <param name="eval_every" value="$(arg eval_every)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="qtable_path" value="$(arg qtable_path)"/>
    <param name="trajectory_csv" value="$(arg trajectory_csv)"/>
    <param name="episode_reset" value="service"/>
    <param name="reset_service" value="/qrecover_fake_magni/reset"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find qrecover_magni)/rviz/qrecover.rviz"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-o $(arg bag_prefix) -e '/odom|/cmd_vel|/tf|/tf_static|/clock|/qrecover/.*'"/>
</launch>
