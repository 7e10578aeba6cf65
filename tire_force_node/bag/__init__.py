"""
Offline tools over rosbag2 bags: make synthetic bags, replay them through the node, compare.

One job per module: ``store`` (open, check and write bags), ``fast_decode`` (bulk numpy
decoding of fixed-layout CDR), ``decode`` (topics to arrays with the shared conversion),
``scenarios`` and ``make_bag`` (synthetic bags), ``samples`` (inputs paired as the node pairs
them), ``metrics``, ``report`` and ``compare`` (the offline comparison), ``replay`` (the
only module that needs rclpy).
"""
