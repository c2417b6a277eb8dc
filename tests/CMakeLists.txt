cmake_minimum_required(VERSION 3.16)
project(mantis_system_tests CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_sim REQUIRED)
find_package(mantis_scanner REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)
find_package(mantis_fusion REQUIRED)
find_package(mantis_bag REQUIRED)

add_library(mantis_desk_scan STATIC src/desk_scan.cpp)
mantis_target_defaults(mantis_desk_scan)
target_include_directories(mantis_desk_scan PUBLIC src)
target_link_libraries(mantis_desk_scan PUBLIC mantis_sim::mantis_sim mantis_scanner::mantis_scanner
  ${OpenCV_LIBS})

add_executable(mantis-scan-demo src/scan_demo_main.cpp)
mantis_target_defaults(mantis-scan-demo)
target_link_libraries(mantis-scan-demo PRIVATE mantis_desk_scan CLI11::CLI11)
mantis_install_verb(mantis-scan-demo)

if(BUILD_TESTING)
  mantis_add_gtest(test_sim_scanner test/test_sim_scanner.cpp LIBS mantis_desk_scan TIMEOUT 300)
  target_compile_definitions(test_sim_scanner PRIVATE
    MANTIS_DEFAULT_WORLD="${MANTIS_WORKSPACE_ROOT}/config/worlds/office4.yaml")

  # Properties of issue 10, in one process: components built directly, one executor.
  find_package(mantis_container REQUIRED)
  set(_system_test_defs
    MANTIS_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_detection/models"
    MANTIS_WORKSPACE_MODELS_DIR="${MANTIS_WORKSPACE_ROOT}/config/models")
  mantis_add_gtest(test_zero_copy_chain test/test_zero_copy_chain.cpp
    LIBS mantis_sim::mantis_sim_components mantis_scanner::mantis_scanner_components
    mantis_fusion::mantis_fusion_components mantis_container::mantis_components ${CMAKE_DL_LIBS}
    TIMEOUT 240)
  target_compile_definitions(test_zero_copy_chain PRIVATE ${_system_test_defs})
  mantis_add_gtest(test_bag_playback test/test_bag_playback.cpp
    LIBS mantis_sim::mantis_sim_components mantis_scanner::mantis_scanner_components
    mantis_fusion::mantis_fusion_components mantis_bag::mantis_bag_ros
    mantis_container::mantis_components ${CMAKE_DL_LIBS} TIMEOUT 300)
  target_compile_definitions(test_bag_playback PRIVATE ${_system_test_defs})

  # Process level: a launch file running as its own process, inspected with the mantis verbs.
  add_test(NAME introspection_scan_desk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_introspection.sh
    ${MANTIS_WORKSPACE_ROOT}/launch_scripts/scan_desk.launch.yaml /scan_desk "/sim_world /scanner_driver"
    "/scanner/stripe_frames /scanner/depth /scanner/points /camera/image_raw /camera/camera_info /tf /tf_static")
  set_tests_properties(introspection_scan_desk PROPERTIES TIMEOUT 120)
  # The whole survey pipeline in one container (kept running after its survey).
  add_test(NAME introspection_desk_survey COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_introspection.sh
    ${MANTIS_WORKSPACE_ROOT}/launch_scripts/desk_survey.launch.yaml /desk_survey_container
    "/sim_world /scanner_driver /fusion_node /detector_node /recorder /desk_survey"
    "/scanner/stripe_frames /scanner/depth /camera/image_raw /fusion/depth /fusion/planes /fusion/points /detections /detections_3d /tf"
    ${CMAKE_INSTALL_PREFIX}/share/mantis_detection/models
    output_dir:=@WORK@/survey models_dir:=@MODELS@ shutdown_when_done:=false sweep_frames:=150
    mrf_iterations:=30)
  set_tests_properties(introspection_desk_survey PROPERTIES TIMEOUT 150 SKIP_RETURN_CODE 77)

  # The desk survey with the detector in the same / a second container (one launch argument, the
  # launch file of the main job), and faults (unload and
  # reload the detector, loads with missing model files). Skips (77) without trained models.
  add_test(NAME desk_survey_distribution_and_faults
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_desk_survey_distribution.sh
    ${MANTIS_WORKSPACE_ROOT}/launch_scripts/desk_survey.launch.yaml
    ${CMAKE_INSTALL_PREFIX}/share/mantis_detection/models
    sweep_frames:=150 mrf_iterations:=30 scan_timeout_s:=30.0 office:=office00)
  set_tests_properties(desk_survey_distribution_and_faults PROPERTIES TIMEOUT 420 SKIP_RETURN_CODE 77)

  # Issue 11, several hosts: the survey split over two network namespaces joined by veth (host A:
  # simulator, scanner, fusion, survey; host B: the detector), one `mantis launch` each, gives
  # the one-container detections, also with the link cut during a scan and restored. Root only
  # (skips, 77, otherwise or without trained models).
  add_test(NAME desk_survey_split_hosts
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_desk_survey_split_hosts.sh
    ${MANTIS_WORKSPACE_ROOT}/launch_scripts/desk_survey.launch.yaml
    ${CMAKE_INSTALL_PREFIX}/share/mantis_detection/models
    sweep_frames:=150 mrf_iterations:=30 scan_timeout_s:=30.0 office:=office00)
  set_tests_properties(desk_survey_split_hosts PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
  # Issue 11, DDS Security across vendors: a secured container on Fast DDS called by the secured
  # `mantis component` verb on Cyclone, and the other way round; unsecured clients find nothing.
  add_test(NAME secure_crossvendor_services
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_secure_crossvendor_services.sh)
  set_tests_properties(secure_crossvendor_services PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77)
endif()
