"""tire_force_replay talks only to its own node: a namesake or a second W/force publisher."""

import time

from bag_test_utils import make_drive_bag, run_tool
from geometry_msgs.msg import WrenchStamped
from node_test_utils import DISCOVERY_S, ros_context, start_node, stop_process
import pytest
from rclpy.node import Node

pytestmark = pytest.mark.ros


@pytest.fixture
def running_node(tmp_path):
    """Run a tire_force_node of the default name, model dugoff, as a user left it running."""
    process = start_node(tmp_path / 'node.log', '-p', 'model:=dugoff')
    try:
        with ros_context() as context:  # running: its publishers are in the graph
            observer = Node('observer', context=context)
            wait_for(lambda: observer.get_publishers_info_by_topic('/rear_left/force'),
                     'the node')
            observer.destroy_node()
        yield process
    finally:
        stop_process(process)


def wait_for(predicate, what):
    """Poll ``predicate`` (no spinning needed: graph queries) for DISCOVERY_S."""
    deadline = time.monotonic() + DISCOVERY_S
    while not predicate():
        assert time.monotonic() < deadline, f'{what} is not discovered'
        time.sleep(0.05)


def test_a_running_namesake_is_refused_without_attach(tmp_path, running_node):
    bag = make_drive_bag(tmp_path / 'drive', rate=10.0, duration=0.5)
    done = run_tool('tire_force_replay', bag, tmp_path / 'out', '--switch',
                    '0.2:modified_dugoff')
    assert done.returncode == 1, done.stdout
    assert ('tire_force_replay: error: a node named /tire_force_node is already running; '
            'use --attach or --node-name') in done.stderr
    assert not (tmp_path / 'out').exists()
    assert running_node.poll() is None  # the user's node is left alone


def test_a_second_force_publisher_is_refused_before_sending(tmp_path, running_node):
    # Sent at the recorded pace (5 s): the replay checks again at its end, by when a peer
    # that DDS discovers late (up to one 3 s announcement period) is in its graph.
    bag = make_drive_bag(tmp_path / 'drive', rate=10.0, duration=5.0)
    with ros_context() as context:
        intruder = Node('intruder', context=context)
        intruder.create_publisher(WrenchStamped, '/rear_left/force', 10)
        # A participant started after it sees it (as the replay's will) before the replay.
        with ros_context() as other:
            observer = Node('observer', context=other)
            wait_for(lambda: len(observer.get_publishers_info_by_topic('/rear_left/force'))
                     == 2, 'the intruder')
            observer.destroy_node()
        try:
            done = run_tool('tire_force_replay', bag, tmp_path / 'out', '--attach', '--rate',
                            '1.0')
        finally:
            intruder.destroy_node()
    assert done.returncode == 1, done.stdout
    assert ('/rear_left/force is published by ' in done.stderr
            and 'not by /tire_force_node alone' in done.stderr)
    # Named once the graph has the intruder's node information.
    assert '/intruder' in done.stderr or 'a node the graph does not name yet' in done.stderr
    assert 'sent' not in done.stdout and not (tmp_path / 'out').exists()
