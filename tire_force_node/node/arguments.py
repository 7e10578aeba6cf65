"""
The command line of ``tire_force_node`` before ROS starts: ``--help``, unknown and bad arguments.

Everything after ``--ros-args`` (up to a lone ``--``) belongs to ROS; the only other argument
the node takes is ``-h``/``--help``. Checked before ``rclpy.init``, so that a bad command
line ends with one line on stderr rather than an rcl traceback (``tire_force_replay`` passes
the node's last lines on as its own error):

* ``-h``/``--help``: the usage and an interface summary on stdout, exit status 0;
* any other argument outside ``--ros-args``: ``tire_force_node: error: ...``, exit status 2;
* a ROS argument that rcl cannot parse (a missing or broken ``--params-file``, a ``-p``
  without ``:=``, a bad ``--log-level``): ``tire_force_node: error: ...`` naming it, exit
  status 1 (as for an invalid parameter value);
* an argument after ``--ros-args`` that ROS does not know: ``tire_force_node: error: ...``,
  exit status 2.
"""

from __future__ import annotations

import argparse
import re
import sys
from typing import Callable, List, Optional, Sequence, TextIO

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.utilities import remove_ros_args
from tire_force_node.node.config_file import scalar
from tire_force_node.node.parameters import NODE_SETTINGS

PROG = 'tire_force_node'
#: Exit status of a command line the node does not understand (as argparse uses).
USAGE_ERROR = 2
#: Exit status of a ROS argument rcl cannot parse (as for invalid parameter values).
ROS_ARGUMENT_ERROR = 1
# rcl appends the C source location of every error it passes on: ", at /path/file.c:123".
_SOURCE_LOCATION = re.compile(r'\s*,? at \S+\.c:\d+')

DESCRIPTION = """\
The tire-force node: per-wheel slip and load in, geometry_msgs/WrenchStamped tire forces out,
the model chosen and tuned through ROS parameters.

Topics, for each wheel W of the parameter wheels, relative to the node's namespace:
  in  W/slip       geometry_msgs/Vector3Stamped: vector.x = slip ratio, vector.y = slip
                   angle (rad), vector.z = camber (rad)
  in  W/load       geometry_msgs/WrenchStamped: wrench.force.z = normal load Fz (N)
  in  W/velocity   geometry_msgs/TwistStamped, optional: twist.linear.x = wheel-plane
                   speed (m/s); the parameter speed when none is within
                   velocity_timeout of the slip
  out W/force      geometry_msgs/WrenchStamped, one per slip with a fresh load: force
                   (Fx, Fy, Fz) in N, torque (0, 0, Mz) in N*m, the slip's stamp
  out W/force/<model>  the same for every model, with publish_all_models
  out /diagnostics diagnostic_msgs/DiagnosticArray, one status per wheel at 1 Hz"""

EPILOG = """\
ROS arguments (after --ros-args): --params-file FILE, -p NAME:=VALUE, -r FROM:=TO,
-r __ns:=/NAMESPACE, -r __node:=NAME, --log-level LEVEL, as for any ROS node.

Examples:
  tire_force_node --ros-args --params-file config/tire_force_node.yaml -p model:=dugoff
  tire_force_node --ros-args -p dugoff.mu0:=0.9 -r __ns:=/car1

A parameter override (-p or params file) that matches no parameter of the node is logged
as a warning and ignored. Every parameter with its meaning, unit and range:
config/tire_force_node.yaml and docs/node_parameters.md; the full interface (field mapping,
stale and bad-input rules, QoS, diagnostics): docs/node.md."""


def _parameter_lines() -> str:
    lines = ['Parameters (default, unit; all but the read-only ones settable at runtime):']
    for setting in NODE_SETTINGS:
        notes = [n for n in (setting.unit, 'read-only' if setting.read_only else '') if n]
        lines.append(f'  {setting.name} = {scalar(setting.default)}'
                     + (f' ({", ".join(notes)})' if notes else ''))
    lines.append('  W.frame_id = W (frame_id of the outputs of wheel W)')
    lines.append('  <model>.<param> (every parameter of every model, e.g. dugoff.mu0)')
    return '\n'.join(lines)


def parser() -> argparse.ArgumentParser:
    """Return the parser of the node's own (non-ROS) arguments, for ``--help``."""
    result = argparse.ArgumentParser(
        prog=PROG, add_help=False, allow_abbrev=False,
        formatter_class=argparse.RawDescriptionHelpFormatter,
        usage=f'{PROG} [-h] [--ros-args ROS_ARGUMENTS... [--]]',
        description=DESCRIPTION + '\n\n' + _parameter_lines(), epilog=EPILOG)
    result.add_argument('-h', '--help', action='store_true', help='show this help and exit')
    return result


def ros_error_text(error: BaseException) -> str:
    """Return rcl's text of a ROS argument error on one line, without C source locations."""
    return _SOURCE_LOCATION.sub('', ' '.join(str(error).split()))


def _error(prog: str, text: str, status: int, stderr: TextIO) -> int:
    print(f'{prog}: error: {text}', file=stderr)
    return status


def check(argv: Sequence[str], stdout: Optional[TextIO] = None,
          stderr: Optional[TextIO] = None,
          make_parser: Callable[[], argparse.ArgumentParser] = parser) -> Optional[int]:
    """
    Handle the command line ``argv`` (program name first) as far as it ends the program.

    Return the exit status after printing the help or an error line, or ``None`` when the
    node is to run with these arguments. ``make_parser`` gives the help of the node (its
    ``prog`` names it in every line); the default is this node's.
    """
    stdout = stdout or sys.stdout
    stderr = stderr or sys.stderr
    help_parser = make_parser()
    prog = help_parser.prog
    try:
        own: List[str] = remove_ros_args(list(argv))[1:]
    except _rclpy.UnknownROSArgsError as error:
        return _error(prog, f'unknown ROS argument(s) {error}; see {prog} --help',
                      USAGE_ERROR, stderr)
    except _rclpy.RCLError as error:
        return _error(prog, ros_error_text(error), ROS_ARGUMENT_ERROR, stderr)
    arguments, unknown = help_parser.parse_known_args(own)
    if arguments.help:
        help_parser.print_help(stdout)
        return 0
    if unknown:
        return _error(prog, f'unrecognized argument(s): {" ".join(unknown)} (ROS arguments '
                      f'go after --ros-args; see {prog} --help)', USAGE_ERROR, stderr)
    return None
