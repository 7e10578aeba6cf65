"""
ROS messages to and from numbers, shared by the node and the bag tools (never copied).

``conversion`` maps the node's message types to SI values and back (one sign convention,
one set of checks); ``cdr`` reads and writes their plain CDR bytes; ``observed`` lays out
the observed forces' wrenches; ``pairing`` is the node's rule that pairs a slip with its
wheel's load and speed (and drops one whose own was lost), which the offline pairing and the
replay's expected answers call too. Pure Python and numpy: no rclpy import, so the offline
tools run without a ROS install.
"""

from tire_force_node.messages.conversion import InputError, NS_PER_S

__all__ = ['InputError', 'NS_PER_S']
