"""The embedded MuJoCo simulator: worlds from YAML, a TurtleBot3-like robot, RGB-D camera,
laser, odometry and ground truth. A Gazebo stand-in that runs headless on a laptop."""
