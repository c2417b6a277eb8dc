cmake_minimum_required(VERSION 3.16)
project(mantis_detection VERSION 0.1.0 LANGUAGES CXX)
find_package(mantis_cmake REQUIRED)

find_package(OpenCV REQUIRED COMPONENTS core imgproc)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(mantis_detection SHARED
  src/evaluation.cpp
  src/patch_dictionary.cpp
  src/boosting.cpp
  src/synthetic.cpp
  src/patch_detector.cpp
  src/dataset_io.cpp
  src/features3d.cpp
  src/cascade.cpp)
add_library(mantis_detection::mantis_detection ALIAS mantis_detection)
mantis_target_defaults(mantis_detection)
target_include_directories(mantis_detection PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_detection
  PUBLIC opencv_core Eigen3::Eigen
  PRIVATE opencv_imgproc yaml-cpp)

add_executable(mantis-detect src/detect_cli.cpp)
mantis_target_defaults(mantis-detect)
target_link_libraries(mantis-detect PRIVATE mantis_detection CLI11::CLI11)
mantis_install_verb(mantis-detect)

add_executable(mantis-bench-detection bench/bench_detection.cpp)
mantis_target_defaults(mantis-bench-detection)
target_link_libraries(mantis-bench-detection PRIVATE mantis_detection CLI11::CLI11)
mantis_install_verb(mantis-bench-detection)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_detection EXPORT mantis_detectionTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin INCLUDES DESTINATION include)
install(EXPORT mantis_detectionTargets NAMESPACE mantis_detection:: DESTINATION share/mantis_detection/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_detectionConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_detectionConfig.cmake INSTALL_DESTINATION share/mantis_detection/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mantis_detectionConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_detectionConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_detectionConfigVersion.cmake DESTINATION share/mantis_detection/cmake)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  enable_testing()
  mantis_add_gtest(test_evaluation test/test_evaluation.cpp LIBS mantis_detection)
  mantis_add_gtest(test_patch_dictionary test/test_patch_dictionary.cpp LIBS mantis_detection opencv_imgproc)
  mantis_add_gtest(test_boosting test/test_boosting.cpp LIBS mantis_detection)
  mantis_add_gtest(test_patch_detector test/test_patch_detector.cpp LIBS mantis_detection TIMEOUT 200)
  mantis_add_gtest(test_dataset_io test/test_dataset_io.cpp LIBS mantis_detection yaml-cpp)
  mantis_add_gtest(test_features3d test/test_features3d.cpp LIBS mantis_detection opencv_imgproc TIMEOUT 200)
  # CLI: the hand-computed case of test_evaluation (AP 8.4/11, max F1 0.75) through mantis-detect.
  add_test(NAME test_cli_eval COMMAND mantis-detect eval
    --detections ${CMAKE_CURRENT_SOURCE_DIR}/test/data/eval_detections.json
    --ground-truth ${CMAKE_CURRENT_SOURCE_DIR}/test/data/eval_ground_truth.json --json --name patch3d)
  set_tests_properties(test_cli_eval PROPERTIES
    PASS_REGULAR_EXPRESSION "\\{\"classes\": \\{\"mug\": \\{\"patch3d\": \\{\"ap\": 0.763636, \"max_f1\": 0.75,")
  add_test(NAME test_cli_eval_bad_input COMMAND mantis-detect eval
    --detections ${CMAKE_CURRENT_SOURCE_DIR}/test/data/eval_detections.json
    --ground-truth ${CMAKE_CURRENT_SOURCE_DIR}/test/data/eval_detections.json)
  set_tests_properties(test_cli_eval_bad_input PROPERTIES WILL_FAIL TRUE)
  mantis_add_gtest(test_cascade test/test_cascade.cpp LIBS mantis_detection opencv_imgproc TIMEOUT 200)
endif()
