<?xml version="1.0"?>
<package format="3">
  <name>mantis_container</name>
  <version>0.1.0</version>
  <description>Component container process and the ROS 2 YAML launch system (`mantis launch`).</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_interfaces</depend>
  <depend>yaml-cpp</depend>
  <depend>cli11</depend>
  <test_depend>gtest</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
