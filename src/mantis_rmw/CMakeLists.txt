cmake_minimum_required(VERSION 3.16)
project(mantis_rmw C CXX)

find_package(mantis_cmake REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)

# Plugins are looked up next to libmantis_rmw.so, so keep both in one folder
# in the build tree as they are in the install tree (lib/).
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)

# ---- interface library (no DDS dependency) ----
add_library(mantis_rmw SHARED
  src/qos.cpp
  src/gid.cpp
  src/environment.cpp
  src/loader.cpp)
add_library(mantis_rmw::mantis_rmw ALIAS mantis_rmw)
mantis_target_defaults(mantis_rmw)
target_include_directories(mantis_rmw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_rmw PRIVATE ${CMAKE_DL_LIBS})

# ---- Cyclone DDS plugin, loaded with dlopen ----
add_library(mantis_rmw_cyclonedds MODULE
  src/cyclonedds/cyclonedds.cpp
  src/cyclonedds/opaque_type.cpp
  src/cyclonedds/config.cpp)
mantis_target_defaults(mantis_rmw_cyclonedds)
set_target_properties(mantis_rmw_cyclonedds PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(mantis_rmw_cyclonedds PRIVATE mantis_rmw CycloneDDS::ddsc)


# ---- benchmark ----
add_executable(mantis-bench-rmw bench/bench_rmw.cpp)
mantis_target_defaults(mantis-bench-rmw)
target_link_libraries(mantis-bench-rmw PRIVATE mantis_rmw CLI11::CLI11)
set_target_properties(mantis-bench-rmw PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
add_dependencies(mantis-bench-rmw mantis_rmw_cyclonedds)
mantis_install_verb(mantis-bench-rmw)

# ---- install + export ----
include(CMakePackageConfigHelpers)
set_target_properties(mantis_rmw PROPERTIES INSTALL_RPATH "$ORIGIN")
set_target_properties(mantis_rmw_cyclonedds PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS mantis_rmw EXPORT mantis_rmwTargets
  LIBRARY DESTINATION lib
  ARCHIVE DESTINATION lib
  RUNTIME DESTINATION bin
  INCLUDES DESTINATION include)
install(TARGETS mantis_rmw_cyclonedds LIBRARY DESTINATION lib)
install(DIRECTORY include/ DESTINATION include)
install(EXPORT mantis_rmwTargets NAMESPACE mantis_rmw:: DESTINATION share/mantis_rmw/cmake)
configure_package_config_file(cmake/mantis_rmwConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_rmwConfig.cmake
  INSTALL_DESTINATION share/mantis_rmw/cmake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_rmwConfig.cmake DESTINATION share/mantis_rmw/cmake)

# ---- tests ----
include(CTest)
if(BUILD_TESTING)
  mantis_add_gtest(test_qos test/test_qos.cpp LIBS mantis_rmw TIMEOUT 30)
  mantis_add_gtest(test_gid test/test_gid.cpp LIBS mantis_rmw TIMEOUT 30)
  mantis_add_gtest(test_loader test/test_loader.cpp LIBS mantis_rmw TIMEOUT 60)
  mantis_add_gtest(test_cyclonedds test/test_cyclonedds.cpp test/test_support.cpp LIBS mantis_rmw TIMEOUT 120)
  add_executable(mantis_rmw_test_peer test/test_peer.cpp test/test_support.cpp)
  mantis_target_defaults(mantis_rmw_test_peer)
  target_link_libraries(mantis_rmw_test_peer PRIVATE mantis_rmw)
  mantis_add_gtest(test_multiprocess test/test_multiprocess.cpp test/test_support.cpp LIBS mantis_rmw TIMEOUT 120)
  target_compile_definitions(test_multiprocess PRIVATE
    MANTIS_RMW_TEST_PEER="$<TARGET_FILE:mantis_rmw_test_peer>")
  add_dependencies(test_multiprocess mantis_rmw_test_peer mantis_rmw_cyclonedds)
  add_dependencies(test_cyclonedds mantis_rmw_cyclonedds)

  # Interop with a plain Cyclone DDS application using an idlc-generated type.
  idlc_generate(TARGET mantis_rmw_interop_types FILES test/interop_types.idl)
  mantis_add_gtest(test_interop test/test_interop.cpp test/test_support.cpp
    LIBS mantis_rmw mantis_rmw_interop_types CycloneDDS::ddsc TIMEOUT 60)
  add_dependencies(test_interop mantis_rmw_cyclonedds)
endif()
