"""
Counters of the slip estimator and their ``diagnostic_msgs/DiagnosticStatus`` report.

Level, judged over the last report period:

* ERROR when no joint_states, no IMU or no odometry message arrived in it (no output);
* WARN when joint_states were answered with nothing because the IMU or the odometry was
  stale, when a wheel's joint was missing, when messages were rejected (unstamped, not
  finite), when a message waited out ``max_wait`` (its stack delivers late), when
  joint_states never arrived (gaps in their stamps: lost on the way) or time jumped back;
* OK otherwise.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import partial
from typing import Dict, List, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

from tire_force_node.node.counter_delta import growth_text, rate_text

#: Counters whose growth in a period makes the status WARN.
PROBLEMS = ('stale_imu', 'stale_odom', 'missing_joints', 'rejected', 'waited_out',
            'missed_joint_states', 'time_jumps')
INPUTS = ('joint_states', 'imu', 'odom')


@dataclass
class EstimatorCounters:
    """Totals since start: messages in, cycles answered, and every kind of problem."""

    joint_states: int = 0
    imu: int = 0
    odom: int = 0
    cycles: int = 0
    stale_imu: int = 0
    stale_odom: int = 0
    missing_joints: int = 0
    rejected: int = 0
    waited_out: int = 0
    #: joint_states that never arrived, from the gaps in their stamps.
    missed_joint_states: int = 0
    #: Backwards jumps of the joint_states stamps (looped bag, simulator reset).
    time_jumps: int = 0
    held: int = 0
    airborne: Dict[str, int] = field(default_factory=dict)
    last_problem: str = ''
    #: What the parameters leave out of the observed forces ('' none), as logged once.
    unobserved: str = ''

    def snapshot(self) -> 'EstimatorCounters':
        """Return a copy, to compare the next report with."""
        return replace(self, airborne=dict(self.airborne))


def level(now: EstimatorCounters, before: EstimatorCounters) -> Tuple[bytes, str]:
    """Return (level, message) for the period between two snapshots."""
    silent = [name for name in INPUTS if getattr(now, name) == getattr(before, name)]
    if silent:
        return DiagnosticStatus.ERROR, f'no {" and no ".join(silent)} input in the period'
    grown = growth_text(now, before, PROBLEMS)
    if grown:
        return DiagnosticStatus.WARN, f'{grown}; last: {now.last_problem}'
    return DiagnosticStatus.OK, 'publishing slip, load and velocity'


def status(name: str, wheels: Sequence[str], now: EstimatorCounters,
           before: EstimatorCounters, period_s: float) -> DiagnosticStatus:
    """Return the status for a period of ``period_s`` s (``name``: the node's name)."""
    code, message = level(now, before)
    rate = partial(rate_text, now, before, period_s=period_s)
    values: List[Tuple[str, str]] = [(f'{topic}_rate_hz', rate(topic)) for topic in INPUTS]
    values += [(f'{topic}_messages', str(getattr(now, topic))) for topic in INPUTS]
    values += [(key, str(getattr(now, key))) for key in ('cycles', *PROBLEMS, 'held')]
    values += [(f'{wheel}_airborne', str(now.airborne.get(wheel, 0))) for wheel in wheels]
    values.append(('last_problem', now.last_problem))
    values.append(('observed_force', now.unobserved or 'all observed'))
    return DiagnosticStatus(level=code, name=name, message=message, hardware_id=name,
                            values=[KeyValue(key=k, value=v) for k, v in values])
