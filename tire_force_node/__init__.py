"""
tire_force_node: tire forces from wheel slip and load, live (ROS 2) and offline.

Rooms, each importing only the rooms below it: ``models`` (pure numpy) at the bottom;
``messages`` and ``common`` (shared, no rclpy); ``paper`` (the paper's study); ``node``
(the live rclpy node); ``bag`` (offline tools over bags) and ``fitting`` (parameter fits).
"""
