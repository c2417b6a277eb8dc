cmake_minimum_required(VERSION 3.16)
project(mantis_cli CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_interfaces REQUIRED)
find_package(CLI11 REQUIRED)

# `mantis VERB ...` -> `mantis-VERB ...` from PATH; `mantis bench AREA` -> `mantis-bench-AREA`.
add_executable(mantis src/mantis_main.cpp)
mantis_target_defaults(mantis)
mantis_install_verb(mantis)

# `mantis interface list | show TYPE`
add_executable(mantis-interface src/interface_verb.cpp)
mantis_target_defaults(mantis-interface)
target_link_libraries(mantis-interface PRIVATE mantis_interfaces::mantis_interfaces CLI11::CLI11)
mantis_install_verb(mantis-interface)

if(BUILD_TESTING)
  add_test(NAME mantis_dispatch_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_dispatch.sh $<TARGET_FILE:mantis>
      $<TARGET_FILE:mantis-interface>)
  set_tests_properties(mantis_dispatch_test PROPERTIES TIMEOUT 60)
endif()
