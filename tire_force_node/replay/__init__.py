"""
A bag replayed through a live ``tire_force_node`` and recorded (``tire_force_replay``).

``schedule`` (what is sent and what the node's rules say comes back; no rclpy), ``player``
(the node started as a process, and the rclpy player that talks to it), ``replay`` (flow
control and the command line). The one offline room that needs rclpy.
May import ``models``, ``messages`` (the node's pairing rule among them: ``messages.pairing``),
``common`` and ``bag``.

>>> from tire_force_node.replay import replay_main  # tire_force_replay's main(argv)
"""

from tire_force_node.replay.replay import main as replay_main

__all__ = ['replay_main']
