"""
Offline tools over rosbag2 bags: make synthetic bags, replay them through the node, compare.

One job per module: ``topics`` (the node's topic names and types), ``errors`` (one-line
errors and warnings), ``store`` (open, check and write bags), ``fast_decode`` (bulk numpy
decoding of fixed-layout CDR), ``decode`` (topics to arrays with the shared conversion),
``progress`` (progress bars), ``options`` (command lines: option values and ROS names
checked while parsing), ``scenarios`` and ``make_bag`` (synthetic bags), ``vehicle_sim``
and ``vehicle_bag`` (the ``vehicle`` scenario: a simulated car recorded as a stack records
it), ``samples`` (inputs paired as the node pairs them), ``metrics``, ``comparison``,
``truth`` (estimated inputs against a simulated truth), ``report`` and ``compare`` (the
offline comparison), ``replay`` (the only module that needs rclpy).
May import the models, ``messages``, ``common``, the paper's definitions and, for the
replay and the pairing rule it must follow, the node's ``wheel_inputs``.
"""
