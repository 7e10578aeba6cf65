"""
The live nodes: ``tire_force_node`` and ``tire_slip_estimator``.

``tire_force_node``: per-wheel slip/load/velocity in, forces out; ``tire_slip_estimator``:
a car's joint_states, imu and odom in, those per-wheel inputs out.

Both nodes' parts: ``serve`` (the one start and stop path), ``raw_endpoints`` (QoS without
event handlers, inputs read from raw CDR), ``counter_delta`` (a diagnostics period's growth),
``stamp_gaps`` (inputs the node never saw, from gaps in their stamps), ``pipeline``
(``tire_force_pipeline``: both nodes in one process, each cycle answered in its callback).
The force node's: ``force_node`` (the rclpy node and ``main``), ``wheel_state`` (a wheel's
inputs, held and queued slips), ``graph_watch`` (mismatched peers, namesakes), ``parameters`` (the
parameter table and validation), ``arguments`` (the command line, shared), ``config_file``
(the generated params YAML), ``messages.pairing``'s rule (a slip with its load and speed),
``batch`` (one model call per batch), ``diagnostics`` and ``endpoint_check``
(``/diagnostics``, peers). The estimator's: ``slip_estimator`` (the rclpy node and
``main``), ``estimator_parameters`` (descriptors of the estimation room's specs),
``estimator_diagnostics``, ``observed_publisher`` (the observed forces, live),
``force_markers`` (MarkerArray arrows of W/force), and
``pair_config`` (the pair's generated params YAML). May import rclpy, the models, the
estimation room, ``messages`` and ``common``; no model's equations, no kinematics.
"""

from tire_force_node.node.force_node import main, TireForceNode
from tire_force_node.node.slip_estimator import SlipEstimator

__all__ = ['SlipEstimator', 'TireForceNode', 'main']
