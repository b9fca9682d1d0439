<launch>
  <!-- The floorsight simulator as a Gazebo stand-in (TurtleBot3 topic names). -->
  <arg name="world" default="line_following"/>
  <arg name="profile" default="waffle"/>
  <arg name="size" default="424x240"/>
  <arg name="x" default=""/>
  <arg name="y" default=""/>
  <arg name="yaw" default=""/>
  <param name="/use_sim_time" value="true"/>
  <node name="sim_bridge" pkg="floorsight_ros" type="sim_bridge" output="screen">
    <param name="world" value="$(arg world)"/>
    <param name="profile" value="$(arg profile)"/>
    <param name="size" value="$(arg size)"/>
    <param name="x" value="$(arg x)" if="$(eval arg('x') != '')"/>
    <param name="y" value="$(arg y)" if="$(eval arg('y') != '')"/>
    <param name="yaw" value="$(arg yaw)" if="$(eval arg('yaw') != '')"/>
  </node>
</launch>
