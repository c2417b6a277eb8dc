cmake_minimum_required(VERSION 3.16)
project(mantis_sim VERSION 0.1.0 LANGUAGES CXX)
find_package(mantis_cmake REQUIRED)

find_package(embree 3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(urdfdom REQUIRED)
find_package(fcl REQUIRED)

add_library(mantis_sim SHARED
  src/world.cpp
  src/world_yaml.cpp
  src/mesh_builder.cpp
  src/objects.cpp
  src/camera.cpp
  src/scene_meshes.cpp
  src/renderer.cpp
  src/laser_scanner.cpp
  src/lidar.cpp
  src/base.cpp
  src/door_dynamics.cpp
  src/arm.cpp
  src/arm_contacts.cpp
  src/sim_dynamics.cpp
  src/generator.cpp
  src/map_export.cpp
  src/ground_truth.cpp
)
add_library(mantis_sim::mantis_sim ALIAS mantis_sim)
mantis_target_defaults(mantis_sim)
target_include_directories(mantis_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
# Eigen and cv::Mat appear in the public API; Embree, yaml-cpp stay private.
target_link_libraries(mantis_sim
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE embree opencv_imgproc opencv_imgcodecs yaml-cpp Threads::Threads urdfdom::urdfdom_model fcl)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_sim EXPORT mantis_simTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin)
install(EXPORT mantis_simTargets NAMESPACE mantis_sim:: DESTINATION share/mantis_sim/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_simConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_simConfig.cmake
  INSTALL_DESTINATION share/mantis_sim/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mantis_simConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_simConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_simConfigVersion.cmake
  DESTINATION share/mantis_sim/cmake)
install(FILES WORLD_FORMAT.md DESTINATION share/mantis_sim)

add_executable(mantis_sim_cli apps/mantis_sim_main.cpp)
set_target_properties(mantis_sim_cli PROPERTIES OUTPUT_NAME mantis-sim)
mantis_target_defaults(mantis_sim_cli)
target_link_libraries(mantis_sim_cli PRIVATE mantis_sim CLI11::CLI11 opencv_imgproc opencv_imgcodecs)
mantis_install_verb(mantis_sim_cli)

add_executable(mantis_bench_sim bench/bench_sim.cpp)
set_target_properties(mantis_bench_sim PROPERTIES OUTPUT_NAME mantis-bench-sim)
mantis_target_defaults(mantis_bench_sim)
target_link_libraries(mantis_bench_sim PRIVATE mantis_sim CLI11::CLI11)
target_compile_definitions(mantis_bench_sim PRIVATE MANTIS_SIM_ROBOT_URDF="${CMAKE_INSTALL_PREFIX}/share/mantis_sim/robot/mantis.urdf")
mantis_install_verb(mantis_bench_sim)

# ---- runtime component (the only part linking the runtime) ------------------------------------
find_package(mantis_runtime REQUIRED)
find_package(mantis_container REQUIRED)
add_library(mantis_sim_components SHARED src/components/sim_world.cpp)
add_library(mantis_sim::mantis_sim_components ALIAS mantis_sim_components)
mantis_target_defaults(mantis_sim_components)
target_compile_definitions(mantis_sim_components PRIVATE
  MANTIS_SIM_INSTALLED_WORLDS_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_sim/worlds"
  MANTIS_SIM_SOURCE_WORLDS_DIR="${MANTIS_WORKSPACE_ROOT}/config/worlds"
  MANTIS_SIM_INSTALLED_ROBOT_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_sim/robot"
  MANTIS_SIM_SOURCE_ROBOT_DIR="${MANTIS_WORKSPACE_ROOT}/config/robot")
target_include_directories(mantis_sim_components PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_sim_components
  PUBLIC mantis_sim mantis_runtime::mantis_runtime mantis_container::mantis_components)
install(TARGETS mantis_sim_components EXPORT mantis_simTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin)
mantis_register_component(TARGET mantis_sim_components PLUGIN mantis_sim::SimWorld EXECUTABLE sim_world)
install(FILES ${MANTIS_WORKSPACE_ROOT}/config/worlds/office4.yaml DESTINATION share/mantis_sim/worlds)
install(FILES ${MANTIS_WORKSPACE_ROOT}/config/sim_world.yaml DESTINATION share/mantis_sim/config)
install(FILES ${MANTIS_WORKSPACE_ROOT}/config/robot/mantis.urdf DESTINATION share/mantis_sim/robot)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  enable_testing()
  foreach(unit world_yaml objects generator renderer laser_scanner lidar base door_dynamics arm sim_dynamics map_export ground_truth)
    mantis_add_gtest(test_${unit} test/test_${unit}.cpp LIBS mantis_sim TIMEOUT 120)
  endforeach()
  target_compile_definitions(test_generator PRIVATE MANTIS_SIM_WORLDS_DIR="${MANTIS_WORKSPACE_ROOT}/config/worlds")
  target_link_libraries(test_map_export PRIVATE yaml-cpp)
  target_compile_definitions(test_arm PRIVATE MANTIS_SIM_ROBOT_DIR="${MANTIS_WORKSPACE_ROOT}/config/robot")
  target_compile_definitions(test_sim_dynamics PRIVATE MANTIS_SIM_ROBOT_DIR="${MANTIS_WORKSPACE_ROOT}/config/robot")
  mantis_add_gtest(test_sim_world test/test_sim_world.cpp LIBS mantis_sim_components TIMEOUT 120)
  target_compile_definitions(test_sim_world PRIVATE MANTIS_SIM_WORLDS_DIR="${MANTIS_WORKSPACE_ROOT}/config/worlds")
endif()
