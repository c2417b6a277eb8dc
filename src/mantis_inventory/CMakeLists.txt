cmake_minimum_required(VERSION 3.16)
project(mantis_inventory VERSION 0.1.0 LANGUAGES CXX)
find_package(mantis_cmake REQUIRED)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(mantis_sim REQUIRED)
find_package(mantis_detection REQUIRED)

# Survey scoring, report and figures: no runtime dependency.
add_library(mantis_inventory SHARED src/matching.cpp src/survey_report.cpp src/figures.cpp)
add_library(mantis_inventory::mantis_inventory ALIAS mantis_inventory)
mantis_target_defaults(mantis_inventory)
target_include_directories(mantis_inventory PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_inventory
  PUBLIC opencv_core Eigen3::Eigen mantis_sim::mantis_sim mantis_detection::mantis_detection
  PRIVATE opencv_imgproc opencv_imgcodecs)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_inventory EXPORT mantis_inventoryTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin INCLUDES DESTINATION include)
install(EXPORT mantis_inventoryTargets NAMESPACE mantis_inventory:: DESTINATION share/mantis_inventory/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_inventoryConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_inventoryConfig.cmake INSTALL_DESTINATION share/mantis_inventory/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mantis_inventoryConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_inventoryConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_inventoryConfigVersion.cmake DESTINATION share/mantis_inventory/cmake)

# DeskSurvey: the runtime component (the library above stays free of the runtime).
find_package(mantis_runtime REQUIRED)
find_package(mantis_container REQUIRED)
add_library(mantis_inventory_components SHARED src/components/desk_survey.cpp)
mantis_target_defaults(mantis_inventory_components)
target_compile_definitions(mantis_inventory_components PRIVATE
  MANTIS_INVENTORY_INSTALLED_WORLD="${CMAKE_INSTALL_PREFIX}/share/mantis_sim/worlds/office4.yaml"
  MANTIS_INVENTORY_SOURCE_WORLD="${MANTIS_WORKSPACE_ROOT}/config/worlds/office4.yaml")
target_link_libraries(mantis_inventory_components PUBLIC mantis_inventory
  mantis_runtime::mantis_runtime mantis_container::mantis_components)
mantis_register_component(TARGET mantis_inventory_components PLUGIN mantis_inventory::DeskSurvey
  EXECUTABLE desk_survey)
install(TARGETS mantis_inventory_components LIBRARY DESTINATION lib)
# Parameters of the survey and of its recorder (launch_scripts/desk_survey.launch.yaml).
install(FILES ${MANTIS_WORKSPACE_ROOT}/config/desk_survey.yaml ${MANTIS_WORKSPACE_ROOT}/config/recorder.yaml
  DESTINATION share/mantis_inventory/config)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  enable_testing()
  mantis_add_gtest(test_matching test/test_matching.cpp LIBS mantis_inventory)
  find_package(yaml-cpp REQUIRED)
  mantis_add_gtest(test_survey_report test/test_survey_report.cpp LIBS mantis_inventory yaml-cpp)
  mantis_add_gtest(test_figures test/test_figures.cpp LIBS mantis_inventory opencv_imgcodecs)
  mantis_add_gtest(test_desk_survey test/test_desk_survey.cpp LIBS mantis_inventory_components)
  target_compile_definitions(test_desk_survey PRIVATE
    MANTIS_INVENTORY_TEST_WORLD="${MANTIS_WORKSPACE_ROOT}/config/worlds/office4.yaml")
endif()
