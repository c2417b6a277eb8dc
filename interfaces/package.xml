<?xml version="1.0"?>
<package format="3">
  <name>mantis_interfaces</name>
  <version>0.1.0</version>
  <description>ROS 2 (Jazzy) message and service definitions, their C++ generator, the XCDR1 codec, type metadata and the type registry.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <buildtool_depend>python3</buildtool_depend>
  <depend>mantis_cmake</depend>
  <test_depend>gtest</test_depend>
  <test_depend>nodejs</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
