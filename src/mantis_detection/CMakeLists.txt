cmake_minimum_required(VERSION 3.16)
project(mantis_detection VERSION 0.1.0 LANGUAGES CXX)
find_package(mantis_cmake REQUIRED)

find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(mantis_detection SHARED
  src/evaluation.cpp
  src/patch_dictionary.cpp
  src/mat_pool.cpp
  src/boosting.cpp
  src/synthetic.cpp
  src/patch_detector.cpp
  src/dataset_io.cpp
  src/features3d.cpp
  src/cascade.cpp
  src/scene_dataset.cpp
  src/model_set.cpp
  src/cascade_detector.cpp)
add_library(mantis_detection::mantis_detection ALIAS mantis_detection)
mantis_target_defaults(mantis_detection)
# The detector's kernels are also compiled for AVX-512 (which brings FMA): no contraction of
# a * b + c into one rounding, so every variant computes the values of the baseline build.
set_source_files_properties(src/patch_dictionary.cpp src/patch_detector.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(mantis_detection PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_detection
  PUBLIC opencv_core Eigen3::Eigen
  PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp)

# Simulated datasets: links the simulator, scanner and fusion libraries (the core library above
# does not). Used by `mantis detect dataset` and the shipped-model test.
find_package(mantis_sim REQUIRED)
find_package(mantis_scanner REQUIRED)
find_package(mantis_fusion REQUIRED)
add_library(mantis_detection_simdata SHARED src/sim_dataset.cpp)
add_library(mantis_detection::mantis_detection_simdata ALIAS mantis_detection_simdata)
mantis_target_defaults(mantis_detection_simdata)
target_link_libraries(mantis_detection_simdata
  PUBLIC mantis_detection
  PRIVATE mantis_sim::mantis_sim mantis_scanner::mantis_scanner mantis_fusion::mantis_fusion
    opencv_imgproc yaml-cpp)
target_compile_definitions(mantis_detection_simdata PRIVATE
  MANTIS_DETECTION_SCANNER_CONFIG_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_scanner/config")

add_executable(mantis-detect src/detect_cli.cpp)
mantis_target_defaults(mantis-detect)
target_link_libraries(mantis-detect PRIVATE mantis_detection mantis_detection_simdata CLI11::CLI11
  opencv_imgproc opencv_imgcodecs yaml-cpp)
mantis_install_verb(mantis-detect)

add_executable(mantis-bench-detection bench/bench_detection.cpp)
mantis_target_defaults(mantis-bench-detection)
target_link_libraries(mantis-bench-detection PRIVATE mantis_detection CLI11::CLI11)
mantis_install_verb(mantis-bench-detection)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_detection mantis_detection_simdata EXPORT mantis_detectionTargets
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
  mantis_add_gtest(test_patch_detector test/test_patch_detector.cpp LIBS mantis_detection opencv_imgproc TIMEOUT 200)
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
  mantis_add_gtest(test_scene_dataset test/test_scene_dataset.cpp LIBS mantis_detection opencv_imgcodecs)
  target_compile_definitions(test_scene_dataset PRIVATE
    MANTIS_DETECTION_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/test/data")
  mantis_add_gtest(test_model_set test/test_model_set.cpp LIBS mantis_detection yaml-cpp TIMEOUT 300)
  mantis_add_gtest(test_cascade_detector test/test_cascade_detector.cpp LIBS mantis_detection TIMEOUT 200)
  # Regenerates the manifest's small scene set through sim + scanner + fusion (a few scenes).
  mantis_add_gtest(test_shipped_models test/test_shipped_models.cpp LIBS mantis_detection_simdata
    mantis_detection TIMEOUT 300)
  target_compile_definitions(test_shipped_models PRIVATE
    MANTIS_DETECTION_WORKSPACE_ROOT="${MANTIS_WORKSPACE_ROOT}")
  # CLI: detections saved by `eval --models --save-detections` score the same through
  # `eval --detections` (two generated scenes, the shipped models).
  add_test(NAME test_cli_save_detections COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/test_cli_save_detections.sh
    $<TARGET_FILE:mantis-detect> ${MANTIS_WORKSPACE_ROOT}/config/models)
  set_tests_properties(test_cli_save_detections PROPERTIES TIMEOUT 200)
  # CLI: the hand-made dataset through `mantis-detect import` (3 labels, 1 of 2 scenes with depth).
  add_test(NAME test_cli_import COMMAND mantis-detect import
    --dataset ${CMAKE_CURRENT_SOURCE_DIR}/test/data/tiny_dataset --json)
  set_tests_properties(test_cli_import PROPERTIES PASS_REGULAR_EXPRESSION
    "\\{\"scenes\": 2, \"with_depth\": 1, \"with_floor\": 1, \"labels\": \\{\"cup\": \\{\"count\": 2, \"difficult\": 1\\}, \"mug\": \\{\"count\": 1, \"difficult\": 0\\}\\}\\}")
endif()

# --- components (DetectorNode) ---
# The runtime adapter (src/components, include/mantis_detection/components); the mantis_detection
# library above keeps no runtime dependency. Built only where the runtime and container are found.
find_package(mantis_runtime QUIET)
find_package(mantis_container QUIET)
if(mantis_runtime_FOUND AND mantis_container_FOUND)
  add_library(mantis_detection_components SHARED
    src/components/detector_node.cpp src/components/box_geometry.cpp)
  mantis_target_defaults(mantis_detection_components)
  target_compile_definitions(mantis_detection_components PRIVATE
    MANTIS_DETECTION_INSTALLED_MODELS_DIR="${CMAKE_INSTALL_PREFIX}/share/mantis_detection/models"
    MANTIS_DETECTION_SOURCE_MODELS_DIR="${MANTIS_WORKSPACE_ROOT}/config/models")
  target_link_libraries(mantis_detection_components PUBLIC mantis_detection
    mantis_runtime::mantis_runtime mantis_container::mantis_components)
  mantis_register_component(TARGET mantis_detection_components PLUGIN mantis_detection::DetectorNode
    EXECUTABLE detector_node)
  install(TARGETS mantis_detection_components LIBRARY DESTINATION lib)
  # The shipped models (written by `mantis detect train`) and the node's parameters.
  if(EXISTS ${MANTIS_WORKSPACE_ROOT}/config/models/manifest.yaml)
    install(DIRECTORY ${MANTIS_WORKSPACE_ROOT}/config/models/ DESTINATION share/mantis_detection/models)
  endif()
  install(FILES ${MANTIS_WORKSPACE_ROOT}/config/detector.yaml DESTINATION share/mantis_detection/config)
  if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
    mantis_add_gtest(test_box_geometry test/components/test_box_geometry.cpp src/components/box_geometry.cpp
      LIBS mantis_detection)
    mantis_add_gtest(test_detector_node test/components/test_detector_node.cpp
      LIBS mantis_detection_components TIMEOUT 200)
    target_compile_definitions(test_detector_node PRIVATE
      MANTIS_DETECTION_MODELS_DIR="${MANTIS_WORKSPACE_ROOT}/config/models")
  endif()
endif()
