<?xml version="1.0"?>
<package format="3">
  <name>mantis_runtime</name>
  <version>0.1.0</version>
  <description>Mantis client library (the rclcpp role): context, nodes, typed and serialized publishers/subscriptions with zero-copy intra-process delivery, executors, timers, clocks, services, graph, logging, parameters.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_interfaces</depend>
  <depend>mantis_rmw</depend>
  <depend>spdlog</depend>
  <test_depend>gtest</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
