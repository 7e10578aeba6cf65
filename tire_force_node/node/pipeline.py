"""
The pair in one process: ``tire_slip_estimator`` and ``tire_force_node``, no DDS hop between.

``tire_force_pipeline`` runs both nodes, under their own names, in one executor: each has
its parameters (the pair's YAML applies unchanged, ``ros2 param`` reaches either), and
the topics are the pair's (``W/slip``, ``W/load``, ``W/velocity``, ``W/force``, markers,
``/diagnostics``). The force node subscribes to no input: the estimator hands the cycles
it publishes straight to :meth:`TireForceNode.answer_cycles` in the same callback, so the
forces of a cycle go out before the next message is taken, bit-identical to the two
processes' (the same values, the same models). When the process has fallen behind, the
joint_states waiting are estimated and their forces computed as one block.
"""

from __future__ import annotations

import os
import sys
from typing import Any, Optional, Sequence

from tire_force_node.node.force_node import TireForceNode
from tire_force_node.node.serve import serve
from tire_force_node.node.slip_estimator import _parser, SlipEstimator

NODE_NAME = 'tire_force_pipeline'


def make_pipeline(**kwargs: Any) -> SlipEstimator:
    """
    Return the estimator with its force node attached (``estimator.companions``).

    ``kwargs`` go to both nodes (``context=``, ``namespace=``). Destroying the estimator
    destroys the force node too.
    """
    estimator = SlipEstimator(**kwargs)
    try:
        force = TireForceNode(subscribe_inputs=False, **kwargs)
    except BaseException:
        estimator.destroy_node()
        raise
    estimator.on_cycles = force.answer_cycles
    estimator.companions = (force,)
    destroy = estimator.destroy_node

    def destroy_both() -> None:
        force.destroy_node()
        destroy()

    estimator.destroy_node = destroy_both  # serve() destroys the node it was given
    return estimator


def main(args: Optional[Sequence[str]] = None) -> int:
    """Run both nodes until SIGINT or SIGTERM; return the exit status (1: bad parameters)."""
    os.environ.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')
    return serve(list(sys.argv if args is None else args), NODE_NAME, make_pipeline, _parser)
