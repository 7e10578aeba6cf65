"""Test-wide set-up: DDS confined to this machine, in a ROS domain of this test process."""

import os

# Every process these tests start inherits this: discovery on localhost only, and a domain
# per pytest process so concurrent runs on one machine never see each other's nodes.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(100 + os.getpid() % 100)
