<?xml version="1.0"?>
<package format="3">
  <name>mantis_detection</name>
  <version>0.1.0</version>
  <description>Object detection algorithms: PASCAL-style evaluation, patch dictionary over
    intensity/gradient/depth, Gentle AdaBoost, sliding-window patch detector with depth-based
    candidate pruning. No runtime dependency.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <depend>yaml-cpp</depend>
  <!-- simulated datasets only (library mantis_detection_simdata, mantis-detect dataset) -->
  <depend>mantis_sim</depend>
  <depend>mantis_scanner</depend>
  <depend>mantis_fusion</depend>
  <!-- runtime dependencies of the DetectorNode component only (src/components) -->
  <depend>mantis_interfaces</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <build_depend>libcli11-dev</build_depend>
  <test_depend>gtest</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
