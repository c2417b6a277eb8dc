# Conventions shared by every Mantis package.
#
#   find_package(mantis_cmake REQUIRED)   # right after project()
#   mantis_target_defaults(<target>)      # C++20 + warnings on one target
#   mantis_add_gtest(<name> <sources...> LIBS <libs...>)
#   mantis_add_executable_verb(<target>)  # installs into bin/ (mantis-VERB)
#
# Variables set for the including package:
#   MANTIS_SHARED_DATA_DIR  ../shared/data next to the workspace root (may not exist;
#                           tests must skip when it is absent). Override with the
#                           environment variable MANTIS_SHARED_DATA.
#   MANTIS_WORKSPACE_ROOT   the folder holding colcon.meta above this package.

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Mantis default: Release)" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(MANTIS_CCACHE ccache)
if(MANTIS_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MANTIS_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${MANTIS_CCACHE})
endif()

# Find the workspace root (the folder with colcon.meta) above the current package.
set(_mantis_dir "${CMAKE_CURRENT_SOURCE_DIR}")
set(MANTIS_WORKSPACE_ROOT "")
foreach(_i RANGE 6)
  if(EXISTS "${_mantis_dir}/colcon.meta")
    set(MANTIS_WORKSPACE_ROOT "${_mantis_dir}")
    break()
  endif()
  get_filename_component(_mantis_dir "${_mantis_dir}" DIRECTORY)
endforeach()
if(DEFINED ENV{MANTIS_SHARED_DATA})
  set(MANTIS_SHARED_DATA_DIR "$ENV{MANTIS_SHARED_DATA}")
elseif(MANTIS_WORKSPACE_ROOT)
  get_filename_component(MANTIS_SHARED_DATA_DIR "${MANTIS_WORKSPACE_ROOT}/../shared/data" ABSOLUTE)
else()
  set(MANTIS_SHARED_DATA_DIR "")
endif()

function(mantis_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor>)
endfunction()

# mantis_add_gtest(name src... [LIBS lib...] [TIMEOUT s])
# Adds a GTest executable run by ctest, with MANTIS_SHARED_DATA_DIR compiled in.
function(mantis_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "LIBS" ${ARGN})
  find_package(GTest REQUIRED)
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  mantis_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MANTIS_SHARED_DATA_DIR="${MANTIS_SHARED_DATA_DIR}"
    MANTIS_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()

# Installs an executable target into bin/ so `mantis VERB` (mantis-VERB) and
# `mantis bench AREA` (mantis-bench-AREA) find it on PATH.
function(mantis_install_verb target)
  install(TARGETS ${target} RUNTIME DESTINATION bin)
endfunction()

# CTest (colcon test runs ctest with dashboard mode, which needs DartConfiguration.tcl).
include(CTest)

# Every package installs its manifest to share/<pkg>/ so tools can find the package
# ($(find-pkg-share pkg) in launch files, the component index).
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/package.xml" AND PROJECT_NAME)
  install(FILES "${CMAKE_CURRENT_SOURCE_DIR}/package.xml" DESTINATION share/${PROJECT_NAME})
endif()
