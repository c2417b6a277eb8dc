<?xml version="1.0"?>
<package format="3">
  <name>mantis_rmw</name>
  <version>0.1.0</version>
  <description>Mantis middleware interface (participants, writers, readers of serialised CDR samples, QoS, graph discovery) and its Cyclone DDS and Fast DDS plugins.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>cyclonedds</depend>
  <depend>fastrtps</depend>
  <depend>fastcdr</depend>
  <depend>libssl-dev</depend>
  <depend>tinyxml2</depend>
  <build_depend>libcli11-dev</build_depend>
  <test_depend>gtest</test_depend>
  <test_depend>iproute2</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
