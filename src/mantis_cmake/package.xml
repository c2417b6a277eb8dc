<?xml version="1.0"?>
<package format="3">
  <name>mantis_cmake</name>
  <version>0.1.0</version>
  <description>Shared CMake conventions for Mantis packages: C++20, warnings, Release default, ccache, data paths.</description>
  <maintainer email="dev@mantis.invalid">Mantis developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>cmake</buildtool_depend>
  <export><build_type>cmake</build_type></export>
</package>
