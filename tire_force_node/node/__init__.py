"""
The live node ``tire_force_node``: per-wheel slip/load/velocity topics in, forces out.

Its parts: ``force_node`` (the rclpy node and ``main``), ``parameters`` (the parameter
table and validation), ``arguments`` (the command line), ``config_file`` (the generated
params YAML), ``wheel_inputs`` (pairing a slip with its load and speed), ``batch`` (one
model call per batch), ``diagnostics`` and ``endpoint_check`` (``/diagnostics``, peers).
May import rclpy, the models, ``messages`` and ``common``; no model's equations.
"""

from tire_force_node.node.force_node import main, TireForceNode

__all__ = ['TireForceNode', 'main']
