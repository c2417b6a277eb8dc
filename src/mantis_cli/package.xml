<?xml version="1.0"?>
<package format="3">
  <name>mantis_cli</name>
  <version>0.1.0</version>
  <description>The git-style `mantis` command (runs mantis-VERB from PATH) and the interface, topic, node, param and service verbs.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_interfaces</depend>
  <depend>cli11</depend>
  <depend>mantis_runtime</depend>
  <depend>yaml-cpp</depend>
  <test_depend>gtest</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
