<?xml version="1.0"?>
<package format="3">
  <name>mantis_scanner</name>
  <version>0.1.0</version>
  <description>Laser-line scanner algorithms: sub-pixel stripe extraction, triangulation and raster resampling, camera / laser / stage / hand-eye calibration, device back-ends (recorded frames, serial stage + V4L2 camera), PLY output; the mantis-scanner verbs and mantis-bench-scanner.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <build_depend>mantis_cmake</build_depend>
  <depend>libopencv-dev</depend>
  <depend>eigen</depend>
  <depend>libceres-dev</depend>
  <depend>yaml-cpp</depend>
  <depend>libcli11-dev</depend>
  <depend>libspdlog-dev</depend>
  <depend>mantis_interfaces</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <test_depend>gtest</test_depend>
  <test_depend>mantis_sim</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
