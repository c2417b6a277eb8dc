<?xml version="1.0"?>
<package format="3">
  <name>mantis_sim</name>
  <version>0.1.0</version>
  <description>Simulated office for Mantis: world model and YAML format, procedural objects, Embree ray-traced camera, line-laser scanner frames, 2-D LIDAR, differential-drive base, world generator and map export.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>libembree-dev</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>libcli11-dev</depend>
  <depend>libtbb-dev</depend>
  <depend>liburdfdom-dev</depend>
  <depend>libfcl-dev</depend>
  <depend>mantis_interfaces</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <test_depend>gtest</test_depend>
  <test_depend>benchmark</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
