<launch>
  <!-- The garbage detector alone, on a robot's camera. Topics are relative: set ns (or
       ROS_NAMESPACE) for a namespaced robot, remap for other names (camera_info is the
       image topic's sibling, as image_transport pairs them). Examples:
       TurtleBot3 / Gazebo:  roslaunch floorsight_ros garbage_detector.launch
       RealSense (realsense2_camera, aligned depth):
         roslaunch floorsight_ros garbage_detector.launch
           rgb:=/camera/color/image_raw depth:=/camera/aligned_depth_to_color/image_raw
           base_frame:=base_link
       Noetic Waffle Pi (cv_camera: RGB only, JPEG, images stamped 'camera'):
         roslaunch floorsight_ros garbage_detector.launch
           rgb:=/cv_camera/image_raw transport:=compressed use_depth:=false
           camera_frame:=camera_rgb_optical_frame -->
  <arg name="pipeline" default="floor"/>
  <arg name="rgb" default="camera/rgb/image_raw"/>
  <arg name="depth" default="camera/depth/image_raw"/>
  <arg name="transport" default="raw"/>
  <arg name="use_depth" default="auto"/>
  <arg name="map_frame" default="map"/>
  <arg name="base_frame" default="base_footprint"/>
  <arg name="camera_frame" default=""/>            <!-- overrides the images' frame_id -->
  <arg name="map" default="map"/>                  <!-- map_server's topic; /map in a namespace -->
  <arg name="use_map" default="true"/>
  <arg name="out" default=""/>
  <node name="garbage_detector" pkg="floorsight_ros" type="garbage_detector" output="screen">
    <remap from="camera/rgb/image_raw" to="$(arg rgb)"/>
    <remap from="camera/depth/image_raw" to="$(arg depth)"/>
    <remap from="map" to="$(arg map)"/>
    <param name="pipeline" value="$(arg pipeline)"/>
    <param name="transport" value="$(arg transport)"/>
    <param name="use_depth" value="$(arg use_depth)"/>
    <param name="map_frame" value="$(arg map_frame)"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="use_map" value="$(arg use_map)"/>
    <param name="out" value="$(arg out)"/>
  </node>
</launch>
