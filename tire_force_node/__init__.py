"""tire_force_node: tire forces from wheel slip and load, live (ROS 2) and offline."""
