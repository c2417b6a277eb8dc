cmake_minimum_required(VERSION 3.16)
project(mantis_container CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_runtime REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

# Launch files: parsing/validation and process supervision (no runtime dependency).
add_library(mantis_launch SHARED src/launch_parser.cpp src/supervisor.cpp)
mantis_target_defaults(mantis_launch)
target_include_directories(mantis_launch PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_launch PRIVATE yaml-cpp)

add_executable(mantis-launch src/launch_main.cpp)
mantis_target_defaults(mantis-launch)
target_link_libraries(mantis-launch PRIVATE mantis_launch CLI11::CLI11)
mantis_install_verb(mantis-launch)

# Components: factory table, component manager (composition services), container process.
add_library(mantis_components SHARED src/component_manager.cpp)
mantis_target_defaults(mantis_components)
target_include_directories(mantis_components PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_components PUBLIC mantis_runtime::mantis_runtime
  PRIVATE mantis_launch yaml-cpp ${CMAKE_DL_LIBS})
# Installed libraries find their siblings (libmantis_launch.so) without LD_LIBRARY_PATH.
set_target_properties(mantis_launch mantis_components PROPERTIES INSTALL_RPATH "$ORIGIN")

add_executable(mantis_container src/container_main.cpp)
mantis_target_defaults(mantis_container)
target_link_libraries(mantis_container PRIVATE mantis_components)
install(TARGETS mantis_container RUNTIME DESTINATION lib/mantis_container)
install(TARGETS mantis_container RUNTIME DESTINATION bin)

add_executable(mantis-component src/component_verb.cpp)
mantis_target_defaults(mantis-component)
target_link_libraries(mantis-component PRIVATE mantis_components mantis_launch CLI11::CLI11)
mantis_install_verb(mantis-component)

install(TARGETS mantis_launch mantis_components EXPORT mantis_containerTargets
  LIBRARY DESTINATION lib)
install(DIRECTORY include/ DESTINATION include)
install(FILES cmake/mantis_register_component.cmake DESTINATION share/mantis_container/cmake)
install(EXPORT mantis_containerTargets NAMESPACE mantis_container::
  DESTINATION share/mantis_container/cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/mantis_containerConfig.cmake
  "include(CMakeFindDependencyMacro)\nfind_dependency(mantis_runtime)\n"
  "include(\"\${CMAKE_CURRENT_LIST_DIR}/mantis_containerTargets.cmake\")\n"
  "include(\"\${CMAKE_CURRENT_LIST_DIR}/mantis_register_component.cmake\")\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_containerConfig.cmake
  DESTINATION share/mantis_container/cmake)

if(BUILD_TESTING)
  mantis_add_gtest(test_launch_parser test/test_launch_parser.cpp LIBS mantis_launch)
  mantis_add_gtest(test_supervisor test/test_supervisor.cpp LIBS mantis_launch TIMEOUT 120)

  # Test components, indexed in a staging prefix inside the build folder.
  add_library(mantis_container_test_components SHARED test/components/test_components.cpp)
  mantis_target_defaults(mantis_container_test_components)
  target_link_libraries(mantis_container_test_components PUBLIC mantis_components)
  set(_prefix ${CMAKE_CURRENT_BINARY_DIR}/test_prefix)
  file(MAKE_DIRECTORY ${_prefix}/share/mantis_container_test)
  set(_lib $<TARGET_FILE:mantis_container_test_components>)
  file(GENERATE OUTPUT ${_prefix}/share/ament_index/resource_index/mantis_components/mantis_container_test
    CONTENT "mantis_container_test::Talker;${_lib}\nmantis_container_test::Listener;${_lib}\nmantis_container_test::Throwing;${_lib}\nmantis_container_test::BadCallback;${_lib}\nmantis_container_test::Blocker;${_lib}\n")
  mantis_add_gtest(test_component_manager test/test_component_manager.cpp
    LIBS mantis_components mantis_container_test_components TIMEOUT 240)
  target_include_directories(test_component_manager PRIVATE test)
  target_compile_definitions(test_component_manager PRIVATE MANTIS_TEST_PREFIX="${_prefix}")

  # 1,000 load/unload cycles under heaptrack: nothing grows, nothing is left at exit.
  add_executable(component_reload_cycles test/component_reload_cycles.cpp)
  mantis_target_defaults(component_reload_cycles)
  target_link_libraries(component_reload_cycles PRIVATE mantis_components
    mantis_container_test_components)
  target_include_directories(component_reload_cycles PRIVATE test)
  target_compile_definitions(component_reload_cycles PRIVATE MANTIS_TEST_PREFIX="${_prefix}")
  add_test(NAME component_reload_leak_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_reload_leaks.sh
    $<TARGET_FILE:component_reload_cycles>)
  set_tests_properties(component_reload_leak_test PROPERTIES TIMEOUT 300)

  # The container process driven from outside: services, the component verb, launch.
  add_test(NAME container_system_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_container_system.sh
    $<TARGET_FILE:mantis_container> $<TARGET_FILE:mantis-component> ${_prefix})
  set_tests_properties(container_system_test PROPERTIES TIMEOUT 180)

  # One launch file, the listener composed or in a second process (one launch argument).
  add_test(NAME launch_placement_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_launch_placement.sh
    $<TARGET_FILE:mantis-launch> $<TARGET_FILE:mantis_container> ${_prefix}
    ${CMAKE_CURRENT_SOURCE_DIR}/test/launch/talk_listen.launch.yaml)
  set_tests_properties(launch_placement_test PROPERTIES TIMEOUT 120)

  # The same component tests on Fast DDS (when mantis_rmw has that plugin):
  # <test>_fastdds with MANTIS_RMW_IMPLEMENTATION=fastdds (the processes the
  # scripts start inherit it).
  if("fastdds" IN_LIST mantis_rmw_IMPLEMENTATIONS)
    add_test(NAME test_component_manager_fastdds COMMAND test_component_manager)
    add_test(NAME container_system_test_fastdds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_container_system.sh
      $<TARGET_FILE:mantis_container> $<TARGET_FILE:mantis-component> ${_prefix})
    add_test(NAME launch_placement_test_fastdds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_launch_placement.sh
      $<TARGET_FILE:mantis-launch> $<TARGET_FILE:mantis_container> ${_prefix}
      ${CMAKE_CURRENT_SOURCE_DIR}/test/launch/talk_listen.launch.yaml)
    add_test(NAME component_reload_leak_test_fastdds COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/test_reload_leaks.sh
      $<TARGET_FILE:component_reload_cycles>)
    set_tests_properties(component_reload_leak_test_fastdds PROPERTIES TIMEOUT 300
      ENVIRONMENT "MANTIS_RMW_IMPLEMENTATION=fastdds")
    set_tests_properties(test_component_manager_fastdds PROPERTIES TIMEOUT 240
      ENVIRONMENT "MANTIS_RMW_IMPLEMENTATION=fastdds")
    set_tests_properties(container_system_test_fastdds PROPERTIES TIMEOUT 180
      ENVIRONMENT "MANTIS_RMW_IMPLEMENTATION=fastdds")
    set_tests_properties(launch_placement_test_fastdds PROPERTIES TIMEOUT 120
      ENVIRONMENT "MANTIS_RMW_IMPLEMENTATION=fastdds")
  endif()
endif()
