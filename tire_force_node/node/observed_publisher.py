"""
The slip estimator's observed forces: the causal observer stepped each cycle, published.

Per cycle, :class:`~tire_force_node.estimation.live_observer.LiveObserver` (the offline
tool's equations, causal) gives the forces of the joint_states stamp, and
:func:`~tire_force_node.messages.observed.observed_wrenches` (the offline tool's message
fields) which are finite: those go out as ``vehicle/observed_force``,
``front_axle/observed_force``, ``rear_axle/observed_force`` and ``W/observed_force``
(geometry_msgs/WrenchStamped, stamped with the joint_states stamp). An output whose
parameters are missing (``vehicle.yaw_inertia`` 0, a wheel without ``W.effort_is_torque``)
gets no publisher; :meth:`ObservedPublisher.configure` says which in one line.
"""

from __future__ import annotations

from typing import Any, Dict

from geometry_msgs.msg import WrenchStamped
import numpy as np
from rclpy.node import Node
from tire_force_node.estimation import EstimatorConfig
from tire_force_node.estimation.estimator import Inputs
from tire_force_node.estimation.live_observer import LiveObserver, unobserved
from tire_force_node.messages import conversion
from tire_force_node.messages.observed import AXLES, KIND, observed_wrenches, VEHICLE
from tire_force_node.node.raw_endpoints import NO_PUBLISHER_EVENTS


class ObservedPublisher:
    """The observed-force topics of one node, for its current parameter set."""

    def __init__(self, node: Node, qos: Any) -> None:
        """Publish through ``node`` with ``qos``; not configured."""
        self._node, self._qos = node, qos
        self._publishers: Dict[str, Any] = {}
        #: None: not configured yet, or publish_observed_forces false.
        self.observer: LiveObserver | None = None

    def configure(self, config: EstimatorConfig) -> str:
        """Start a new observer for ``config``; return what it does not observe ('' all)."""
        if not config['publish_observed_forces']:
            self.observer = None
            return 'none published (publish_observed_forces is false)'
        self.observer = observer = LiveObserver(config)
        names = [VEHICLE] + (list(AXLES) if observer.settings.yaw_inertia > 0.0 else [])
        names += [w for w, known in zip(config.wheels, observer.settings.torque_known) if known]
        for name in names:
            if name not in self._publishers:
                self._publishers[name] = self._node.create_publisher(
                    WrenchStamped, f'{name}/{KIND}', self._qos,
                    event_callbacks=NO_PUBLISHER_EVENTS)
        return unobserved(observer.settings, config.wheels)

    def publish(self, stamp: int, inputs: Inputs, effort: np.ndarray, normal_load: np.ndarray,
                usable: np.ndarray) -> int:
        """Step the observer by one cycle and publish its finite forces; return how many."""
        observer = self.observer
        if observer is None:  # not published
            return 0
        forces = observer.step(stamp, inputs, effort, normal_load, usable)
        if forces is None:
            return 0
        frame = observer.config['marker_frame']
        sent = 0
        for name, frame_id, values in observed_wrenches(frame, observer.config.wheels,
                                                        *forces.at(0)):
            publisher = self._publishers.get(name)
            if publisher is not None:
                # The serialized bytes of conversion.build_wrench_stamped's message.
                publisher.publish(conversion.wrench_stamped_cdr(stamp, frame_id, *values))
                sent += 1
        return sent
