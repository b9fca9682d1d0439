<launch>
  <!-- The garbage detector alone, on the TurtleBot3 / Gazebo camera topics. -->
  <arg name="pipeline" default="floor"/>
  <node name="garbage_detector" pkg="floorsight_ros" type="garbage_detector" output="screen">
    <param name="pipeline" value="$(arg pipeline)"/>
  </node>
</launch>
