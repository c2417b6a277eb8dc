cmake_minimum_required(VERSION 3.16)
project(mantis_interfaces CXX)

find_package(mantis_cmake REQUIRED)
option(MANTIS_INTERFACES_BUILD_ASAN_FUZZ "Build the codec fuzz test with AddressSanitizer" ON)

set(MANTIS_IDL_GENERATOR ${CMAKE_CURRENT_SOURCE_DIR}/generator/mantis_idl.py)
include(cmake/mantis_generate_interfaces.cmake)
mantis_generate_interfaces(GEN_SOURCES GEN_INCLUDE
  ROOT ${CMAKE_CURRENT_SOURCE_DIR} OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)

set(CODEC_SOURCES src/cdr.cpp src/dynamic.cpp src/registry.cpp)
add_library(mantis_interfaces SHARED ${CODEC_SOURCES} ${GEN_SOURCES})
mantis_target_defaults(mantis_interfaces)
target_include_directories(mantis_interfaces PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${GEN_INCLUDE}>
  $<INSTALL_INTERFACE:include>)
add_library(mantis_interfaces::mantis_interfaces ALIAS mantis_interfaces)

install(TARGETS mantis_interfaces EXPORT mantis_interfacesTargets
  LIBRARY DESTINATION lib ARCHIVE DESTINATION lib RUNTIME DESTINATION bin)
install(DIRECTORY include/ ${GEN_INCLUDE}/ DESTINATION include)
install(FILES cmake/mantis_generate_interfaces.cmake generator/mantis_idl.py
  DESTINATION share/mantis_interfaces/cmake)
foreach(_pkg builtin_interfaces std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs vision_msgs
    tf2_msgs rosgraph_msgs rcl_interfaces composition_interfaces rmw_dds_common trajectory_msgs
    diagnostic_msgs visualization_msgs mantis_msgs)
  install(DIRECTORY ${_pkg}/ DESTINATION share/mantis_interfaces/${_pkg} OPTIONAL)
endforeach()
install(EXPORT mantis_interfacesTargets NAMESPACE mantis_interfaces::
  DESTINATION share/mantis_interfaces/cmake)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/mantis_interfacesConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_interfacesConfig.cmake
  INSTALL_DESTINATION share/mantis_interfaces/cmake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_interfacesConfig.cmake
  DESTINATION share/mantis_interfaces/cmake)

if(BUILD_TESTING)
  add_library(mantis_interfaces_testing STATIC test/random_message.cpp)
  mantis_target_defaults(mantis_interfaces_testing)
  target_link_libraries(mantis_interfaces_testing PUBLIC mantis_interfaces)
  target_include_directories(mantis_interfaces_testing PUBLIC test)

  mantis_add_gtest(test_codec test/test_codec.cpp LIBS mantis_interfaces_testing)
  mantis_add_gtest(test_roundtrip test/test_roundtrip.cpp LIBS mantis_interfaces_testing)
  mantis_add_gtest(test_dynamic test/test_dynamic.cpp LIBS mantis_interfaces_testing)
  mantis_add_gtest(test_type_hash test/test_type_hash.cpp LIBS mantis_interfaces)

  # Conformance against independent ROS 2 tooling (npm @foxglove/rosmsg2-serialization).
  add_executable(mantis_interfaces_conformance test/conformance_tool.cpp)
  mantis_target_defaults(mantis_interfaces_conformance)
  target_link_libraries(mantis_interfaces_conformance PRIVATE mantis_interfaces_testing)
  find_program(NODE_EXECUTABLE node)
  set(_node_modules "${MANTIS_WORKSPACE_ROOT}/tests/js/node_modules")
  if(NODE_EXECUTABLE)
    add_test(NAME cdr_js_conformance
      COMMAND ${NODE_EXECUTABLE} --test ${CMAKE_CURRENT_SOURCE_DIR}/test/js/cdr_conformance.test.js)
    set_tests_properties(cdr_js_conformance PROPERTIES TIMEOUT 300
      ENVIRONMENT "NODE_PATH=${_node_modules};MANTIS_CONFORMANCE_TOOL=$<TARGET_FILE:mantis_interfaces_conformance>;MANTIS_CONFORMANCE_DIR=${CMAKE_CURRENT_BINARY_DIR}/conformance")
  else()
    message(WARNING "node not found: the CDR conformance test is not registered")
  endif()

  # Fuzz-style decoder test under AddressSanitizer + UBSan: the codec compiled again.
  if(MANTIS_INTERFACES_BUILD_ASAN_FUZZ)
    add_executable(test_codec_fuzz_asan test/test_codec_fuzz.cpp test/random_message.cpp
      ${CODEC_SOURCES} ${GEN_SOURCES})
    mantis_target_defaults(test_codec_fuzz_asan)
    target_include_directories(test_codec_fuzz_asan PRIVATE include ${GEN_INCLUDE} test)
    target_compile_options(test_codec_fuzz_asan PRIVATE -fsanitize=address,undefined
      -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
    target_link_options(test_codec_fuzz_asan PRIVATE -fsanitize=address,undefined)
    find_package(GTest REQUIRED)
    target_link_libraries(test_codec_fuzz_asan PRIVATE GTest::gtest GTest::gtest_main)
    add_test(NAME test_codec_fuzz_asan COMMAND test_codec_fuzz_asan)
    set_tests_properties(test_codec_fuzz_asan PROPERTIES TIMEOUT 600
      ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1")
  endif()
endif()
