"""Camera calibration: intrinsics, the camera's mount, camera_info YAML files."""
