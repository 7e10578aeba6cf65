"""
Find the package's share directory and executables however the package was installed.

The share directory (config/, launch/) is looked up in this order:

1. the ament index (a colcon install or a sourced ROS workspace);
2. the source tree, when the package is imported from one (``pip install -e .`` or
   running from a checkout): the directory holding ``package.xml`` next to the package,
   so an edited ``config/`` file is used rather than a copy made at install time;
3. ``<sys.prefix>/share/tire_force_node`` (``pip install .`` installs the data files there).
"""

from __future__ import annotations

import os
from pathlib import Path
import shutil
import sys

PACKAGE = 'tire_force_node'
CONFIG_NAME = 'tire_force_node.yaml'


def _ament_prefix() -> Path | None:
    try:
        from ament_index_python.packages import get_package_prefix
    except ImportError:
        return None
    try:
        return Path(get_package_prefix(PACKAGE))
    except (LookupError, OSError, ValueError):
        # Not in the index, or no AMENT_PREFIX_PATH at all (a plain pip install).
        return None


def _ament_share() -> Path | None:
    prefix = _ament_prefix()
    return None if prefix is None else prefix / 'share' / PACKAGE


def share_directory() -> Path:
    """Return the share directory of the package; raise ``FileNotFoundError`` if none."""
    ament = _ament_share()
    if ament is not None and ament.is_dir():
        return ament
    source_root = Path(__file__).resolve().parents[2]  # <root>/tire_force_node/common/
    if (source_root / 'package.xml').is_file() and (source_root / 'config').is_dir():
        return source_root
    prefix_share = Path(sys.prefix) / 'share' / PACKAGE
    if prefix_share.is_dir():
        return prefix_share
    raise FileNotFoundError(f'no share directory of {PACKAGE}: not in the ament index, not '
                            f'a source tree at {source_root}, no {prefix_share}')


def config_file() -> Path:
    """Return the path of the node's parameter file ``config/tire_force_node.yaml``."""
    return share_directory() / 'config' / CONFIG_NAME


def executable(name: str) -> Path:
    """
    Return the path of the package's executable ``name`` (a console script).

    Found as ``ros2 run`` finds it, ``<prefix>/lib/tire_force_node/<name>`` of the ament
    index (a colcon install), else beside the running Python (a pip install or venv), else
    on ``PATH``; raise ``FileNotFoundError`` naming the places searched.
    """
    places = []
    prefix = _ament_prefix()
    if prefix is not None:
        places.append(prefix / 'lib' / PACKAGE / name)
    places.append(Path(sys.executable).parent / name)
    for place in places:
        if place.is_file() and os.access(place, os.X_OK):
            return place
    found = shutil.which(name)
    if found is not None:
        return Path(found)
    raise FileNotFoundError(f'cannot find the {name} executable: not in '
                            f'{", ".join(map(str, places))} nor on PATH')
