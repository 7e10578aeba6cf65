"""
The command line of ``tire_force_node`` before ROS starts: ROS arguments rcl cannot parse.

Checked before ``rclpy.init``, so that a bad command line ends with one line on stderr
rather than an rcl traceback (``tire_force_replay`` passes the node's last lines on as its
own error):

* a ROS argument that rcl cannot parse (a missing or broken ``--params-file``, a ``-p``
  without ``:=``, a bad ``--log-level``): ``tire_force_node: error: ...`` naming it, exit
  status 1 (as for an invalid parameter value);
* an argument after ``--ros-args`` that ROS does not know: ``tire_force_node: error: ...``,
  exit status 2.
"""

from __future__ import annotations

import re
import sys
from typing import Optional, Sequence, TextIO

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.utilities import remove_ros_args

PROG = 'tire_force_node'
#: Exit status of a command line the node does not understand (as argparse uses).
USAGE_ERROR = 2
#: Exit status of a ROS argument rcl cannot parse (as for invalid parameter values).
ROS_ARGUMENT_ERROR = 1
# rcl appends the C source location of every error it passes on: ", at /path/file.c:123".
_SOURCE_LOCATION = re.compile(r'\s*,? at \S+\.c:\d+')


def ros_error_text(error: BaseException) -> str:
    """Return rcl's text of a ROS argument error on one line, without C source locations."""
    return _SOURCE_LOCATION.sub('', ' '.join(str(error).split()))


def _error(text: str, status: int, stderr: TextIO) -> int:
    print(f'{PROG}: error: {text}', file=stderr)
    return status


def check(argv: Sequence[str], stderr: Optional[TextIO] = None) -> Optional[int]:
    """
    Check the command line ``argv`` (program name first) before ROS starts.

    Return the exit status after printing an error line, or ``None`` when the node is to
    run with these arguments.
    """
    stderr = stderr or sys.stderr
    try:
        remove_ros_args(list(argv))
    except _rclpy.UnknownROSArgsError as error:
        return _error(f'unknown ROS argument(s) {error}', USAGE_ERROR, stderr)
    except _rclpy.RCLError as error:
        return _error(ros_error_text(error), ROS_ARGUMENT_ERROR, stderr)
    return None
