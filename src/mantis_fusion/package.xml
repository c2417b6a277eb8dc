<?xml version="1.0"?>
<package format="3">
  <name>mantis_fusion</name>
  <version>0.1.0</version>
  <description>Depth fusion algorithms: super-resolution MRF (Diebel and Thrun), per-pixel normals,
    dominant-plane extraction by region growing, Middlebury upsampling evaluation. No runtime dependency.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_interfaces</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>libopencv-contrib-dev</depend>
  <depend>libpcl-dev</depend>
  <build_depend>libcli11-dev</build_depend>
  <build_depend>libspdlog-dev</build_depend>
  <test_depend>gtest</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
