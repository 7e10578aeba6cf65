"""
The launch arguments every launch file of the package declares, as plain data (no ROS).

A launch file turns each ``(name, default, description)`` into a ``DeclareLaunchArgument``;
keeping them here gives both launch files the same names, defaults and wording. Also the
rewrite that makes a params file's node sections apply under a ``namespace``.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from typing import List, Tuple

from tire_force_node.common.atomic_write import atomic_path
import yaml

Argument = Tuple[str, str, str]
#: Where the launch files write the namespace-proof copies of params files.
REWRITTEN_DIR = os.path.join(tempfile.gettempdir(), 'tire_force_node_launch')


def standard(params_file: str, nodes: str) -> List[Argument]:
    """
    Return the ``params_file``, ``namespace`` and ``use_sim_time`` arguments.

    :param params_file: the default parameter file (a path in the package's share dir).
    :param nodes: what they apply to, for the descriptions: ``'the node'``, ``'both nodes'``.
    """
    return [
        ('params_file', params_file, f'YAML parameter file of {nodes}'),
        ('namespace', '', f'namespace of {nodes} and their wheel topics'),
        ('use_sim_time', 'false', 'use /clock instead of the system clock'),
    ]


def any_namespace_params(path: str, directory: str) -> str:
    """
    Return a params file whose node sections apply in any namespace: ``path`` or a copy.

    A section keyed by a plain node name (``tire_slip_estimator:``) matches only the node
    of that name in the root namespace, so with ``namespace:=car1`` rcl would silently skip
    it. The copy (written in ``directory``) keys each such section ``/**/NAME:``, as ROS's
    own wildcard syntax does; keys already starting with ``/`` are kept as they are.

    The copy is named by its content (``params_<sha256 prefix>.yaml``) and written once
    (atomically, so two launches at once never see half a file): launching again with the
    same file reuses it, so the copies do not pile up however often the pair is launched
    (one per distinct content, nothing to clean up on exit, which a killed launch would skip).
    """
    with open(path, encoding='utf-8') as stream:
        document = yaml.safe_load(stream)
    if not isinstance(document, dict) or all(str(key).startswith('/') for key in document):
        return path  # nothing to rewrite (or not a params file: the node says what is wrong)
    rewritten = {key if str(key).startswith('/') else f'/**/{key}': value
                 for key, value in document.items()}
    text = yaml.safe_dump(rewritten, sort_keys=False)
    copy = os.path.join(directory,
                        f'params_{hashlib.sha256(text.encode()).hexdigest()[:16]}.yaml')
    try:
        with open(copy, encoding='utf-8') as stream:
            if stream.read() == text:
                return copy  # written by an earlier launch of the same content
    except OSError:
        pass  # not written yet (or unreadable: written anew below)
    with atomic_path(copy) as tmp:
        tmp.write_text(text, encoding='utf-8')
    return copy
