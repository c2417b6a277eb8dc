cmake_minimum_required(VERSION 3.16)
project(mantis_scanner LANGUAGES CXX)

find_package(mantis_cmake REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# ---- library ---------------------------------------------------------------------------------
add_library(mantis_scanner
  src/camera_model.cpp
  src/stripe.cpp
  src/triangulation.cpp
  src/calibration.cpp
  src/rigid_fit.cpp
  src/stage_refinement.cpp
  src/device.cpp
  src/serial_stage.cpp
  src/ply.cpp)
add_library(mantis_scanner::mantis_scanner ALIAS mantis_scanner)
mantis_target_defaults(mantis_scanner)
target_include_directories(mantis_scanner PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_scanner
  PUBLIC opencv_core Eigen3::Eigen
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_videoio Ceres::ceres yaml-cpp
    Threads::Threads)
target_include_directories(mantis_scanner PUBLIC ${OpenCV_INCLUDE_DIRS})

# ---- verbs -----------------------------------------------------------------------------------
add_executable(mantis-scanner src/tools/mantis_scanner_main.cpp)
mantis_target_defaults(mantis-scanner)
target_link_libraries(mantis-scanner PRIVATE mantis_scanner opencv_imgcodecs CLI11::CLI11 spdlog::spdlog)
mantis_install_verb(mantis-scanner)

# Synthetic scenes (pinhole camera, rotating laser plane, plane / box / cylinder): shared by the
# tests and the benchmark, not part of the installed library.
add_library(mantis_scanner_synthetic STATIC test/support/synthetic_scene.cpp)
mantis_target_defaults(mantis_scanner_synthetic)
target_include_directories(mantis_scanner_synthetic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/test/support)
target_link_libraries(mantis_scanner_synthetic PUBLIC mantis_scanner PRIVATE opencv_imgproc)

add_executable(mantis-bench-scanner bench/bench_scanner.cpp)
mantis_target_defaults(mantis-bench-scanner)
target_link_libraries(mantis-bench-scanner PRIVATE mantis_scanner mantis_scanner_synthetic CLI11::CLI11)
mantis_install_verb(mantis-bench-scanner)

# ---- runtime component (the only part linking the runtime) ------------------------------------
find_package(mantis_runtime REQUIRED)
find_package(mantis_container REQUIRED)
add_library(mantis_scanner_components SHARED src/components/scanner_driver.cpp)
add_library(mantis_scanner::mantis_scanner_components ALIAS mantis_scanner_components)
mantis_target_defaults(mantis_scanner_components)
target_compile_definitions(mantis_scanner_components PRIVATE
  MANTIS_SCANNER_CONFIG_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_scanner/config")
target_link_libraries(mantis_scanner_components
  PUBLIC mantis_scanner mantis_runtime::mantis_runtime mantis_container::mantis_components)
mantis_register_component(TARGET mantis_scanner_components PLUGIN mantis_scanner::ScannerDriver
  EXECUTABLE scanner_driver)
install(FILES ${MANTIS_WORKSPACE_ROOT}/config/scanner/sim_camera.yaml
  ${MANTIS_WORKSPACE_ROOT}/config/scanner/sim_laser.yaml
  ${MANTIS_WORKSPACE_ROOT}/config/scanner_driver.yaml
  DESTINATION share/mantis_scanner/config)

# ---- simulator-backed tool and system test (only when mantis_sim is available) ----------------
find_package(mantis_sim QUIET)
if(mantis_sim_FOUND)
  # Calibration of the simulated scanner from rendered checkerboards (tool and test).
  add_library(mantis_scanner_sim_checkerboard STATIC tools/sim_checkerboard.cpp)
  mantis_target_defaults(mantis_scanner_sim_checkerboard)
  target_include_directories(mantis_scanner_sim_checkerboard PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/tools)
  target_link_libraries(mantis_scanner_sim_checkerboard PUBLIC mantis_scanner mantis_sim::mantis_sim
    PRIVATE opencv_imgcodecs opencv_imgproc)
  add_executable(mantis-scanner-sim-calibrate tools/sim_calibrate.cpp)
  mantis_target_defaults(mantis-scanner-sim-calibrate)
  target_link_libraries(mantis-scanner-sim-calibrate PRIVATE mantis_scanner mantis_scanner_sim_checkerboard
    mantis_sim::mantis_sim CLI11::CLI11)
  mantis_install_verb(mantis-scanner-sim-calibrate)
endif()

# ---- install / export ------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_scanner mantis_scanner_components EXPORT mantis_scannerTargets
  ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
install(EXPORT mantis_scannerTargets NAMESPACE mantis_scanner:: DESTINATION share/mantis_scanner/cmake)
configure_package_config_file(cmake/mantis_scannerConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_scannerConfig.cmake
  INSTALL_DESTINATION share/mantis_scanner/cmake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_scannerConfig.cmake DESTINATION share/mantis_scanner/cmake)

# ---- tests -----------------------------------------------------------------------------------
if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  enable_testing()
  set(_libs mantis_scanner mantis_scanner_synthetic opencv_imgcodecs opencv_imgproc opencv_calib3d)
  mantis_add_gtest(test_camera_model test/test_camera_model.cpp LIBS ${_libs} TIMEOUT 60)
  mantis_add_gtest(test_stripe test/test_stripe.cpp LIBS ${_libs} TIMEOUT 60)
  mantis_add_gtest(test_triangulation test/test_triangulation.cpp LIBS ${_libs} TIMEOUT 120)
  mantis_add_gtest(test_calibration test/test_calibration.cpp LIBS ${_libs} TIMEOUT 120)
  mantis_add_gtest(test_stage_refinement test/test_stage_refinement.cpp LIBS ${_libs} TIMEOUT 120)
  mantis_add_gtest(test_rigid_fit test/test_rigid_fit.cpp LIBS ${_libs} TIMEOUT 60)
  mantis_add_gtest(test_device test/test_device.cpp LIBS ${_libs} util TIMEOUT 60)
  mantis_add_gtest(test_ply test/test_ply.cpp LIBS ${_libs} TIMEOUT 60)
  mantis_add_gtest(test_real_data test/test_real_data.cpp LIBS ${_libs} TIMEOUT 240)
  if(mantis_sim_FOUND)
    # SimWorld + ScannerDriver in one process (loopback, PID-derived domain).
    mantis_add_gtest(test_scanner_driver test/test_scanner_driver.cpp
      LIBS mantis_scanner_components mantis_sim::mantis_sim_components TIMEOUT 300)
    target_compile_definitions(test_scanner_driver PRIVATE
      MANTIS_TEST_CONFIG_DIR="${MANTIS_WORKSPACE_ROOT}/config")
    mantis_add_gtest(test_sim_checkerboard test/test_sim_checkerboard.cpp
      LIBS mantis_scanner_sim_checkerboard TIMEOUT 600)
    target_compile_definitions(test_sim_checkerboard PRIVATE
      MANTIS_TEST_CONFIG_DIR="${MANTIS_WORKSPACE_ROOT}/config")
  endif()
  # The desk-scan launch file parses and resolves its packages and plugins.
  find_program(MANTIS_LAUNCH_EXE mantis-launch HINTS ${CMAKE_INSTALL_PREFIX}/bin)
  if(MANTIS_LAUNCH_EXE AND mantis_sim_FOUND)
    add_test(NAME scan_desk_launch_print
      COMMAND ${MANTIS_LAUNCH_EXE} ${MANTIS_WORKSPACE_ROOT}/launch_scripts/scan_desk.launch.yaml --print)
    set_tests_properties(scan_desk_launch_print PROPERTIES TIMEOUT 30
      ENVIRONMENT "MANTIS_PREFIX_PATH=${CMAKE_INSTALL_PREFIX}")
  endif()
endif()
