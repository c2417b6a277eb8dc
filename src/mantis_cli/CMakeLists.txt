cmake_minimum_required(VERSION 3.16)
project(mantis_cli CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_interfaces REQUIRED)
find_package(CLI11 REQUIRED)
find_package(mantis_runtime REQUIRED)
find_package(yaml-cpp REQUIRED)

# `mantis VERB ...` -> `mantis-VERB ...` from PATH; `mantis bench AREA` -> `mantis-bench-AREA`.
add_executable(mantis src/mantis_main.cpp)
mantis_target_defaults(mantis)
mantis_install_verb(mantis)

# `mantis interface list | show TYPE`
add_executable(mantis-interface src/interface_verb.cpp)
mantis_target_defaults(mantis-interface)
target_link_libraries(mantis-interface PRIVATE mantis_interfaces::mantis_interfaces CLI11::CLI11)
mantis_install_verb(mantis-interface)

# Shared pieces of the introspection verbs (hidden CLI node, graph settling, YAML, dynamic client).
add_library(mantis_cli_common STATIC src/cli_common.cpp)
mantis_target_defaults(mantis_cli_common)
target_link_libraries(mantis_cli_common PUBLIC mantis_runtime::mantis_runtime yaml-cpp CLI11::CLI11)

foreach(verb topic node param service)
  add_executable(mantis-${verb} src/${verb}_verb.cpp)
  mantis_target_defaults(mantis-${verb})
  target_link_libraries(mantis-${verb} PRIVATE mantis_cli_common)
  mantis_install_verb(mantis-${verb})
endforeach()

if(BUILD_TESTING)
  add_test(NAME mantis_dispatch_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_dispatch.sh $<TARGET_FILE:mantis>
      $<TARGET_FILE:mantis-interface>)
  set_tests_properties(mantis_dispatch_test PROPERTIES TIMEOUT 60)

  mantis_add_gtest(test_cli_common test/test_cli_common.cpp LIBS mantis_cli_common TIMEOUT 60)
  target_include_directories(test_cli_common PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)

  # A peer process with topics, parameters and a service; the verbs are run against it.
  add_executable(mantis_cli_test_publisher test/cli_test_publisher.cpp)
  mantis_target_defaults(mantis_cli_test_publisher)
  target_link_libraries(mantis_cli_test_publisher PRIVATE mantis_runtime::mantis_runtime)
  add_test(NAME mantis_cli_verbs_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_cli_verbs.sh
      $<TARGET_FILE:mantis_cli_test_publisher> $<TARGET_FILE_DIR:mantis-topic>)
  set_tests_properties(mantis_cli_verbs_test PROPERTIES TIMEOUT 150)
endif()
