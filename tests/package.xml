<?xml version="1.0"?>
<package format="3">
  <name>mantis_system_tests</name>
  <version>0.1.0</version>
  <description>Cross-package scenarios: the simulated scanner feeding the scanner library (desk scans in the office world), the interim demo run by launch_scripts/run.sh, and the properties of the perception pipeline (zero-copy chain, bag playback bit-identity, introspection, distribution, faults).</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_sim</depend>
  <depend>mantis_scanner</depend>
  <depend>mantis_fusion</depend>
  <depend>mantis_bag</depend>
  <depend>mantis_cli</depend>
  <depend>mantis_container</depend>
  <depend>cli11</depend>
  <test_depend>gtest</test_depend>
  <!-- Loaded at run time (component index) by the detector and desk-survey system tests. -->
  <test_depend>mantis_detection</test_depend>
  <test_depend>mantis_inventory</test_depend>
  <test_depend>python3</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
