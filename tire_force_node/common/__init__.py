"""
Helpers every room may use: nothing here knows a tire model's equations or rclpy.

``atomic_write`` (files written whole or not at all), ``plotting`` (matplotlib without a
screen), ``share`` (the package's share directory and executables, found as ``ros2 run``
finds them), ``param_file`` (the node's ROS params YAML read and written without ROS), ``text``
(bounded quotes of user and file text in reasons and logs).
"""
