"""
Find the package's share directory (config/, launch/) however the package was installed.

Looked up in this order:

1. the ament index (a colcon install or a sourced ROS workspace);
2. the source tree, when the package is imported from one (``pip install -e .`` or
   running from a checkout): the directory holding ``package.xml`` next to the package,
   so an edited ``config/`` file is used rather than a copy made at install time;
3. ``<sys.prefix>/share/tire_force_node`` (``pip install .`` installs the data files there).
"""

from __future__ import annotations

from pathlib import Path
import sys

PACKAGE = 'tire_force_node'
CONFIG_NAME = 'tire_force_node.yaml'


def _ament_share() -> Path | None:
    try:
        from ament_index_python.packages import get_package_share_directory
    except ImportError:
        return None
    try:
        return Path(get_package_share_directory(PACKAGE))
    except (LookupError, OSError, ValueError):
        # Not in the index, or no AMENT_PREFIX_PATH at all (a plain pip install).
        return None


def share_directory() -> Path:
    """Return the share directory of the package; raise ``FileNotFoundError`` if none."""
    ament = _ament_share()
    if ament is not None and ament.is_dir():
        return ament
    source_root = Path(__file__).resolve().parent.parent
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
