<launch>
  <!-- Simulator + line follower: roslaunch floorsight_ros line_follow.launch kp:=4 -->
  <arg name="world" default="line_following"/>
  <arg name="kp" default="4.0"/>
  <arg name="color" default="magenta"/>
  <include file="$(find floorsight_ros)/launch/sim_bridge.launch">
    <arg name="world" value="$(arg world)"/>
  </include>
  <node name="line_follower" pkg="floorsight_ros" type="line_follower" output="screen">
    <remap from="image" to="/camera/rgb/image_raw"/>
    <param name="kp" value="$(arg kp)"/>
    <param name="color" value="$(arg color)"/>
  </node>
</launch>
