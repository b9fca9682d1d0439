<launch>
  <!-- The floorsight simulator as a Gazebo TurtleBot3 stand-in:
       roslaunch floorsight_ros sim_bridge.launch profile:=waffle_pi x:=3 y:=-3 yaw:=0 -->
  <arg name="world" default="line_following"/>
  <arg name="profile" default="waffle"/>            <!-- waffle | waffle_pi | d435_floor -->
  <arg name="size" default="424x240"/>              <!-- "" = the profile's own camera -->
  <arg name="camera_rate" default="30"/>
  <arg name="publish_map_odom" default="true"/>     <!-- false when a localiser runs -->
  <arg name="publish_map" default="$(arg publish_map_odom)"/>  <!-- false when map_server runs -->
  <arg name="x" default=""/>
  <arg name="y" default=""/>
  <arg name="yaw" default=""/>
  <param name="/use_sim_time" value="true"/>
  <node name="sim_bridge" pkg="floorsight_ros" type="sim_bridge" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="size" value="$(arg size)"/>
    <param name="camera_rate" value="$(arg camera_rate)"/>
    <param name="publish_map_odom" value="$(arg publish_map_odom)"/>
    <param name="publish_map" value="$(arg publish_map)"/>
    <param name="x" value="$(arg x)" if="$(eval arg('x') != '')"/>
    <param name="y" value="$(arg y)" if="$(eval arg('y') != '')"/>
    <param name="yaw" value="$(arg yaw)" if="$(eval arg('yaw') != '')"/>
  </node>
</launch>
