<launch>
  <!-- Simulator (supermarket aisle, D435-like camera) + garbage detector. Drive with
       /cmd_vel (teleop); markers on /garbage/markers, poses on /garbage/poses. -->
  <include file="$(find floorsight_ros)/launch/sim_bridge.launch">
    <arg name="world" value="supermarket_aisle"/>
    <arg name="profile" value="d435_floor"/>
  </include>
  <node name="garbage_detector" pkg="floorsight_ros" type="garbage_detector" output="screen">
    <param name="pipeline" value="floor"/>
  </node>
</launch>
