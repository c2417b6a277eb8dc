<?xml version="1.0"?>
<package format="3">
  <name>mantis_inventory</name>
  <version>0.1.0</version>
  <description>Desk survey and inventory: matching detections to ground truth, the survey table,
    JSON report, annotated scans and the top-down map figure (library, no runtime dependency),
    and the DeskSurvey component that drives simulator, scanner, fusion and detector.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>mantis_cmake</depend>
  <depend>mantis_interfaces</depend>
  <depend>mantis_runtime</depend>
  <depend>mantis_container</depend>
  <depend>mantis_sim</depend>
  <depend>mantis_detection</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <!-- the survey's pipeline, loaded by launch_scripts/desk_survey.launch.yaml -->
  <exec_depend>mantis_scanner</exec_depend>
  <exec_depend>mantis_fusion</exec_depend>
  <exec_depend>mantis_bag</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <export><build_type>cmake</build_type></export>
</package>
