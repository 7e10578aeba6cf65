"""
Helpers every room may use: nothing here knows a tire model's equations or rclpy.

``atomic_write`` (files written whole or not at all), ``plotting`` (matplotlib without a
screen), ``share`` (the package's share directory and executables, found as ``ros2 run``
finds them), ``param_file`` (the node's ROS params YAML read and written without ROS), ``text``
(bounded quotes of user and file text in reasons and logs), ``launch_arguments`` (the
arguments every launch file declares), ``forked_jobs`` (independent jobs in forked processes),
``wheel_parameters`` (each wheel's model parameters: wheel, axle or shared overrides).
The door holds the light helpers only, so a launch file importing this room stays fast.
"""

from tire_force_node.common.atomic_write import atomic_path, write_text
from tire_force_node.common.text import one_line, quote

__all__ = ['atomic_path', 'one_line', 'quote', 'write_text']
