<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tire_force_node</name>
  <version>0.1.0</version>
  <description>
    Tire forces from wheel slip and wheel load, live and offline: Magic Formula, Dugoff,
    modified Dugoff and MF 6.1 tire models, an rclpy node publishing per-wheel
    geometry_msgs/WrenchStamped with the model switchable at runtime through ROS
    parameters, and rosbag2 replay and model-comparison tools.
  </description>
  <maintainer email="maintainers@tire-force-node.invalid">tire_force_node maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <!-- tire_slip_estimator: its inputs and its force arrows -->
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <!-- launch/tire_force_node.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- The offline tools read and write bags with the rosbags library, on PyPI only: rosdep
       installs it with pip (key python3-rosbags-pip, in rosdistro's python.yaml). -->
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <!-- pytest.ini sets a per-test timeout. -->
  <test_depend>python3-pytest-timeout</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
