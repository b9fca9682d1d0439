"""floorsight: camera vision for ROS mobile robots, on OpenCV.

The core (``floorsight.vision``, ``floorsight.geometry`` …) is pure: numpy arrays in,
numpy arrays or dataclasses out. Adapters (``floorsight.io``, ``floorsight.cli``,
``floorsight.sim``) turn the outside world into core types and back.
"""

__version__ = "0.1.0"
