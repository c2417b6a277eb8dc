cmake_minimum_required(VERSION 3.16)
project(mantis_runtime CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_interfaces REQUIRED)
find_package(mantis_rmw REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)

set(MANTIS_RUNTIME_LEAD_SOURCES "")
set(_lead_cmake ${CMAKE_CURRENT_SOURCE_DIR}/cmake/lead_sources.cmake)
if(EXISTS ${_lead_cmake})
  include(${_lead_cmake})
endif()

add_library(mantis_runtime SHARED
  src/names.cpp
  src/logging.cpp
  src/context.cpp
  src/core.cpp
  src/entities.cpp
  src/executor.cpp
  src/graph.cpp
  src/node.cpp
  src/tf.cpp
  ${MANTIS_RUNTIME_LEAD_SOURCES})
add_library(mantis_runtime::mantis_runtime ALIAS mantis_runtime)
mantis_target_defaults(mantis_runtime)
target_include_directories(mantis_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_runtime
  PUBLIC mantis_interfaces::mantis_interfaces mantis_rmw::mantis_rmw fmt::fmt Threads::Threads
  PRIVATE spdlog::spdlog)
if(COMMAND mantis_runtime_lead_link)
  mantis_runtime_lead_link(mantis_runtime)
endif()
set_target_properties(mantis_runtime PROPERTIES INSTALL_RPATH "$ORIGIN")

# ---- benchmark ----
find_package(CLI11 REQUIRED)
add_executable(mantis-bench-runtime bench/bench_runtime.cpp)
mantis_target_defaults(mantis-bench-runtime)
target_link_libraries(mantis-bench-runtime PRIVATE mantis_runtime CLI11::CLI11)
set_target_properties(mantis-bench-runtime PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
mantis_install_verb(mantis-bench-runtime)

# ---- install + export ----
include(CMakePackageConfigHelpers)
install(TARGETS mantis_runtime EXPORT mantis_runtimeTargets
  LIBRARY DESTINATION lib
  ARCHIVE DESTINATION lib
  RUNTIME DESTINATION bin
  INCLUDES DESTINATION include)
install(DIRECTORY include/ DESTINATION include)
install(EXPORT mantis_runtimeTargets NAMESPACE mantis_runtime:: DESTINATION share/mantis_runtime/cmake)
configure_package_config_file(cmake/mantis_runtimeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_runtimeConfig.cmake
  INSTALL_DESTINATION share/mantis_runtime/cmake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_runtimeConfig.cmake DESTINATION share/mantis_runtime/cmake)

# ---- tests ----
if(BUILD_TESTING)
  if(EXISTS ${_lead_cmake})
    mantis_runtime_lead_tests(mantis_runtime)
  endif()
endif()

# ---- own tests ----
if(BUILD_TESTING)
  add_library(mantis_runtime_test_support STATIC test/test_support.cpp)
  mantis_target_defaults(mantis_runtime_test_support)
  mantis_add_gtest(test_names test/test_names.cpp LIBS mantis_runtime TIMEOUT 30)
  mantis_add_gtest(test_pubsub test/test_pubsub.cpp LIBS mantis_runtime mantis_runtime_test_support TIMEOUT 120)
  mantis_add_gtest(test_executor test/test_executor.cpp LIBS mantis_runtime mantis_runtime_test_support TIMEOUT 120)
  mantis_add_gtest(test_node test/test_node.cpp LIBS mantis_runtime mantis_runtime_test_support TIMEOUT 120)
  mantis_add_gtest(test_tf test/test_tf.cpp LIBS mantis_runtime TIMEOUT 60)
  add_executable(mantis_runtime_test_peer test/test_peer.cpp)
  mantis_target_defaults(mantis_runtime_test_peer)
  target_link_libraries(mantis_runtime_test_peer PRIVATE mantis_runtime)
  mantis_add_gtest(test_multiprocess test/test_multiprocess.cpp LIBS mantis_runtime mantis_runtime_test_support TIMEOUT 180)
  target_compile_definitions(test_multiprocess PRIVATE
    MANTIS_RUNTIME_TEST_PEER="$<TARGET_FILE:mantis_runtime_test_peer>")
  add_dependencies(test_multiprocess mantis_runtime_test_peer)
  mantis_add_gtest(test_type_hash test/test_type_hash.cpp
    LIBS mantis_runtime mantis_runtime_test_support TIMEOUT 60)
  # DDS Security with --enclave: a secured talker process and listener context.
  mantis_add_gtest(test_security test/test_security.cpp
    LIBS mantis_runtime mantis_runtime_test_support mantis_rmw::mantis_rmw_keystore TIMEOUT 120)
  target_compile_definitions(test_security PRIVATE
    MANTIS_RUNTIME_TEST_PEER="$<TARGET_FILE:mantis_runtime_test_peer>")
  add_dependencies(test_security mantis_runtime_test_peer)

  # The suites that use the middleware run a second time on Fast DDS (when
  # mantis_rmw has that plugin): <test>_fastdds, same binary, with
  # MANTIS_RMW_IMPLEMENTATION=fastdds. The first run uses the default (Cyclone DDS).
  if("fastdds" IN_LIST mantis_rmw_IMPLEMENTATIONS)
    foreach(t test_pubsub test_executor test_node test_tf test_multiprocess test_security test_type_hash)
      add_test(NAME ${t}_fastdds COMMAND ${t})
      get_test_property(${t} TIMEOUT _timeout)
      set_tests_properties(${t}_fastdds PROPERTIES TIMEOUT ${_timeout}
        ENVIRONMENT "MANTIS_RMW_IMPLEMENTATION=fastdds")
    endforeach()
  endif()
endif()
