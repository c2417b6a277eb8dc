<?xml version="1.0"?>
<package format="3">
  <name>mantis_bag</name>
  <version>0.1.0</version>
  <description>MCAP (ROS 2 profile) bag storage: writer, reader, rosbag2 directory layout with metadata.yaml, split files, reindex, info, benchmarks and conformance tests.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <depend>mantis_interfaces</depend>
  <depend>libzstd-dev</depend>
  <depend>liblz4-dev</depend>
  <depend>zlib</depend>
  <depend>yaml-cpp</depend>
  <depend>spdlog</depend>
  <build_depend>libcli11-dev</build_depend>
  <test_depend>gtest</test_depend>
  <test_depend>nodejs</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
