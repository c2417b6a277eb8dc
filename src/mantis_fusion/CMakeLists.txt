cmake_minimum_required(VERSION 3.16)
project(mantis_fusion VERSION 0.1.0 LANGUAGES CXX)
find_package(mantis_cmake REQUIRED)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# PCL is used only inside src/pcd_io.cpp (reading PCD files); nothing of it reaches a public header.
# PCL's own CMake config is not used: on Debian 12 it drags in VTK, whose config fails without MPI
# (target MPI::MPI_C). Reading PCD needs only pcl_io and pcl_common, found directly.
find_path(MANTIS_PCL_INCLUDE_DIR pcl/io/pcd_io.h PATH_SUFFIXES pcl-1.13 pcl-1.12 pcl-1.11 pcl-1.10 REQUIRED)
find_library(MANTIS_PCL_IO_LIBRARY pcl_io REQUIRED)
find_library(MANTIS_PCL_COMMON_LIBRARY pcl_common REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)

add_library(mantis_fusion SHARED
  src/camera_model.cpp
  src/mrf.cpp
  src/normals.cpp
  src/planes.cpp
  src/middlebury.cpp
  src/pcd_io.cpp)
add_library(mantis_fusion::mantis_fusion ALIAS mantis_fusion)
mantis_target_defaults(mantis_fusion)
target_include_directories(mantis_fusion PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_fusion
  PUBLIC opencv_core Eigen3::Eigen
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_ximgproc OpenMP::OpenMP_CXX)
set_source_files_properties(src/pcd_io.cpp PROPERTIES COMPILE_OPTIONS "-isystem;${MANTIS_PCL_INCLUDE_DIR}")
target_link_libraries(mantis_fusion PRIVATE ${MANTIS_PCL_IO_LIBRARY} ${MANTIS_PCL_COMMON_LIBRARY})

add_executable(mantis-fusion src/fusion_cli.cpp)
mantis_target_defaults(mantis-fusion)
target_link_libraries(mantis-fusion PRIVATE mantis_fusion opencv_imgcodecs opencv_imgproc CLI11::CLI11 spdlog::spdlog)
mantis_install_verb(mantis-fusion)

add_executable(mantis-bench-fusion bench/bench_fusion.cpp)

mantis_target_defaults(mantis-bench-fusion)
target_link_libraries(mantis-bench-fusion PRIVATE mantis_fusion opencv_imgproc CLI11::CLI11 OpenMP::OpenMP_CXX)
mantis_install_verb(mantis-bench-fusion)


# FusionNode: the runtime component (the library above stays free of the runtime).
find_package(mantis_container REQUIRED)
add_library(mantis_fusion_components SHARED src/components/fusion_node.cpp)
add_library(mantis_fusion::mantis_fusion_components ALIAS mantis_fusion_components)
mantis_target_defaults(mantis_fusion_components)
target_link_libraries(mantis_fusion_components PUBLIC mantis_fusion mantis_container::mantis_components
  PRIVATE opencv_imgproc)
mantis_register_component(TARGET mantis_fusion_components PLUGIN mantis_fusion::FusionNode
  EXECUTABLE fusion_node)
# Exported too, so that system tests can construct FusionNode directly and use its test hooks.
install(TARGETS mantis_fusion_components EXPORT mantis_fusionTargets LIBRARY DESTINATION lib)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_fusion EXPORT mantis_fusionTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin INCLUDES DESTINATION include)
install(EXPORT mantis_fusionTargets NAMESPACE mantis_fusion:: DESTINATION share/mantis_fusion/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_fusionConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_fusionConfig.cmake INSTALL_DESTINATION share/mantis_fusion/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mantis_fusionConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_fusionConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_fusionConfigVersion.cmake DESTINATION share/mantis_fusion/cmake)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  enable_testing()
  mantis_add_gtest(test_mrf test/test_mrf.cpp LIBS mantis_fusion opencv_imgproc)
  mantis_add_gtest(test_normals test/test_normals.cpp LIBS mantis_fusion)
  mantis_add_gtest(test_planes test/test_planes.cpp LIBS mantis_fusion)
  mantis_add_gtest(test_middlebury test/test_middlebury.cpp LIBS mantis_fusion TIMEOUT 200)
  mantis_add_gtest(test_fusion_node test/test_fusion_node.cpp LIBS mantis_fusion_components TIMEOUT 120)
endif()
