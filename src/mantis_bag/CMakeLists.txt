cmake_minimum_required(VERSION 3.16)
project(mantis_bag VERSION 0.1.0 LANGUAGES C CXX)

find_package(mantis_cmake REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(mantis_runtime REQUIRED)
find_package(mantis_container REQUIRED)

set(MANTIS_BAG_SOURCES
  src/codec.cpp
  src/file_output.cpp
  src/mcap_writer.cpp
  src/mcap_reader.cpp
  src/qos_yaml.cpp
  src/metadata.cpp
  src/bag_writer.cpp
  src/bag_reader.cpp)

# yaml-cpp 0.7 exports the plain target name `yaml-cpp`.
set(MANTIS_BAG_PRIVATE_LIBS PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB yaml-cpp spdlog::spdlog)

add_library(mantis_bag SHARED ${MANTIS_BAG_SOURCES})
add_library(mantis_bag::mantis_bag ALIAS mantis_bag)
mantis_target_defaults(mantis_bag)
target_include_directories(mantis_bag PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_bag PRIVATE ${MANTIS_BAG_PRIVATE_LIBS})

# Recorder and player: the part that talks to the middleware (the core library above does not).
add_library(mantis_bag_ros SHARED ros/recorder.cpp ros/player.cpp)
add_library(mantis_bag::mantis_bag_ros ALIAS mantis_bag_ros)
mantis_target_defaults(mantis_bag_ros)
target_link_libraries(mantis_bag_ros PUBLIC mantis_bag mantis_runtime::mantis_runtime
  PRIVATE yaml-cpp spdlog::spdlog)

# The recorder as a composable component (in-process recording inside a container).
add_library(mantis_bag_recorder_component SHARED ros/recorder_node.cpp)
mantis_target_defaults(mantis_bag_recorder_component)
target_link_libraries(mantis_bag_recorder_component PUBLIC mantis_bag_ros
  mantis_container::mantis_components)
mantis_register_component(TARGET mantis_bag_recorder_component PLUGIN mantis_bag::RecorderNode
  EXECUTABLE recorder_node)

# Command-line verbs: one static library of subcommands.
add_library(bag_cli STATIC cli/info_command.cpp cli/reindex_command.cpp
  cli/record_command.cpp cli/play_command.cpp)
mantis_target_defaults(bag_cli)
target_include_directories(bag_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(bag_cli PUBLIC mantis_bag mantis_bag_ros CLI11::CLI11)

add_executable(mantis-bag cli/main.cpp)
mantis_target_defaults(mantis-bag)
target_link_libraries(mantis-bag PRIVATE bag_cli)
mantis_install_verb(mantis-bag)

add_executable(mantis-bench-bag bench/bench_bag.cpp)
mantis_target_defaults(mantis-bench-bag)
target_link_libraries(mantis-bench-bag PRIVATE mantis_bag mantis_bag_ros CLI11::CLI11)
mantis_install_verb(mantis-bench-bag)

install(DIRECTORY include/ DESTINATION include)
install(TARGETS mantis_bag mantis_bag_ros mantis_bag_recorder_component EXPORT mantis_bagTargets
  ARCHIVE DESTINATION lib LIBRARY DESTINATION lib RUNTIME DESTINATION bin)
install(EXPORT mantis_bagTargets NAMESPACE mantis_bag:: DESTINATION share/mantis_bag/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_bagConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_bagConfig.cmake
  INSTALL_DESTINATION share/mantis_bag/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mantis_bagConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_bagConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_bagConfigVersion.cmake
  DESTINATION share/mantis_bag/cmake)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  include(CTest)
  mantis_add_gtest(test_mcap_roundtrip test/test_mcap_roundtrip.cpp LIBS mantis_bag)
  # The CRC test calls the internal codec (exported from the shared library) directly.
  target_include_directories(test_mcap_roundtrip PRIVATE src)
  mantis_add_gtest(test_bag_split test/test_bag_split.cpp LIBS mantis_bag)
  mantis_add_gtest(test_reindex test/test_reindex.cpp LIBS mantis_bag)
  mantis_add_gtest(test_metadata test/test_metadata.cpp LIBS mantis_bag)
  mantis_add_gtest(test_record_play test/test_record_play.cpp
    LIBS mantis_bag_ros mantis_bag_recorder_component TIMEOUT 120)
  target_compile_definitions(test_record_play PRIVATE MANTIS_BAG_CLI="$<TARGET_FILE:mantis-bag>")
  add_dependencies(test_record_play mantis-bag)
  # libmantis_components has no RUNPATH for its own libmantis_launch dependency: point the
  # loader at the container's library folder.
  get_target_property(_components_lib mantis_container::mantis_components LOCATION)
  get_filename_component(_components_dir "${_components_lib}" DIRECTORY)
  set_tests_properties(test_record_play PROPERTIES
    ENVIRONMENT "LD_LIBRARY_PATH=${_components_dir}:$ENV{LD_LIBRARY_PATH}")
  mantis_add_gtest(test_mcap_fuzz test/test_mcap_fuzz.cpp LIBS mantis_bag TIMEOUT 300)

  # The fuzz test again, compiled from the library sources with ASan + UBSan.
  find_package(GTest REQUIRED)
  add_executable(test_mcap_fuzz_asan test/test_mcap_fuzz.cpp ${MANTIS_BAG_SOURCES})
  mantis_target_defaults(test_mcap_fuzz_asan)
  target_include_directories(test_mcap_fuzz_asan PRIVATE include)
  target_compile_options(test_mcap_fuzz_asan PRIVATE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1)
  target_link_options(test_mcap_fuzz_asan PRIVATE -fsanitize=address,undefined)
  target_link_libraries(test_mcap_fuzz_asan PRIVATE ${MANTIS_BAG_PRIVATE_LIBS}
    GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_mcap_fuzz_asan PRIVATE MANTIS_BAG_FUZZ_ITERATIONS=10000
    MANTIS_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}/asan")
  add_test(NAME test_mcap_fuzz_asan COMMAND test_mcap_fuzz_asan)
  set_tests_properties(test_mcap_fuzz_asan PROPERTIES TIMEOUT 300
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1")

  # Conformance with independent readers/writers (@mcap/core, @foxglove/rosmsg2-serialization).
  add_executable(mcap_conformance_tool test/conformance_tool.cpp)
  mantis_target_defaults(mcap_conformance_tool)
  target_link_libraries(mcap_conformance_tool PRIVATE mantis_bag)
  find_program(MANTIS_NODE node)
  if(MANTIS_NODE)
    add_test(NAME mcap_js_conformance
      COMMAND ${MANTIS_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/test/js/mcap_conformance.test.js)
    set_tests_properties(mcap_js_conformance PROPERTIES TIMEOUT 120 ENVIRONMENT
      "NODE_PATH=${MANTIS_WORKSPACE_ROOT}/tests/js/node_modules;MANTIS_BAG_TOOL=$<TARGET_FILE:mcap_conformance_tool>;MANTIS_BAG_CLI=$<TARGET_FILE:mantis-bag>;MANTIS_BAG_TEST_DIR=${CMAKE_CURRENT_BINARY_DIR}/js_conformance")
  else()
    message(WARNING "node not found: mcap_js_conformance test not registered")
  endif()
endif()
