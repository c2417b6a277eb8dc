cmake_minimum_required(VERSION 3.16)
project(mantis_container CXX)

find_package(mantis_cmake REQUIRED)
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

install(TARGETS mantis_launch EXPORT mantis_containerTargets LIBRARY DESTINATION lib)
install(DIRECTORY include/ DESTINATION include)
install(EXPORT mantis_containerTargets NAMESPACE mantis_container::
  DESTINATION share/mantis_container/cmake)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/mantis_containerConfig.cmake
  "include(\"\${CMAKE_CURRENT_LIST_DIR}/mantis_containerTargets.cmake\")\n")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_containerConfig.cmake
  DESTINATION share/mantis_container/cmake)

if(BUILD_TESTING)
  mantis_add_gtest(test_launch_parser test/test_launch_parser.cpp LIBS mantis_launch)
  mantis_add_gtest(test_supervisor test/test_supervisor.cpp LIBS mantis_launch TIMEOUT 120)
endif()
