"""Test-wide set-up: DDS confined to this machine, in a ROS domain of this test process."""

import os

import ros_domain

# Every process these tests start inherits this: discovery on localhost only, and a domain
# this pytest process holds (a lock file) for its lifetime, so concurrent runs on one
# machine never see each other's nodes (test/ros_domain.py).
DOMAIN = ros_domain.claim()
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN.domain)


def pytest_collection_modifyitems(items):
    """Run the colcon packaging test first: under ``make test`` it is one process's share."""
    # Stable sort: the longest test (the whole suite again, under colcon test) starts while
    # the other process takes the rest; every other test keeps its order.
    items.sort(key=lambda item: item.get_closest_marker('colcon') is None)
