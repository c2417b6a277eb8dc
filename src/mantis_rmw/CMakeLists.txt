cmake_minimum_required(VERSION 3.16)
project(mantis_rmw C CXX)

find_package(mantis_cmake REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)
option(MANTIS_RMW_BUILD_FASTDDS "Build the Fast DDS 2.9 plugin libmantis_rmw_fastdds.so" ON)
if(MANTIS_RMW_BUILD_FASTDDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
endif()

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

# ---- Fast DDS plugin, loaded with dlopen ----
if(MANTIS_RMW_BUILD_FASTDDS)
  add_library(mantis_rmw_fastdds MODULE
    src/fastdds/fastdds.cpp
    src/fastdds/opaque_type.cpp)
  mantis_target_defaults(mantis_rmw_fastdds)
  set_target_properties(mantis_rmw_fastdds PROPERTIES
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    INSTALL_RPATH "$ORIGIN")
  target_link_libraries(mantis_rmw_fastdds PRIVATE mantis_rmw fastrtps fastcdr)
  install(TARGETS mantis_rmw_fastdds LIBRARY DESTINATION lib)
endif()


# ---- benchmark ----
add_executable(mantis-bench-rmw bench/bench_rmw.cpp)
mantis_target_defaults(mantis-bench-rmw)
target_link_libraries(mantis-bench-rmw PRIVATE mantis_rmw CLI11::CLI11)
set_target_properties(mantis-bench-rmw PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
add_dependencies(mantis-bench-rmw mantis_rmw_cyclonedds)
if(MANTIS_RMW_BUILD_FASTDDS)
  add_dependencies(mantis-bench-rmw mantis_rmw_fastdds)
endif()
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
  add_executable(mantis_rmw_test_peer test/test_peer.cpp test/test_support.cpp)
  mantis_target_defaults(mantis_rmw_test_peer)
  target_link_libraries(mantis_rmw_test_peer PRIVATE mantis_rmw)

  set(MANTIS_RMW_TEST_BACKENDS cyclonedds)
  if(MANTIS_RMW_BUILD_FASTDDS)
    list(APPEND MANTIS_RMW_TEST_BACKENDS fastdds)
  endif()
  # One executable per backend (a process loads one middleware): the same
  # plugin tests, test_cyclonedds and test_fastdds.
  foreach(backend IN LISTS MANTIS_RMW_TEST_BACKENDS)
    mantis_add_gtest(test_${backend} test/test_backend.cpp test/test_support.cpp LIBS mantis_rmw TIMEOUT 120)
    target_compile_definitions(test_${backend} PRIVATE MANTIS_RMW_TEST_BACKEND="${backend}")
    add_dependencies(test_${backend} mantis_rmw_${backend})
  endforeach()
  target_compile_definitions(test_cyclonedds PRIVATE MANTIS_RMW_TEST_CYCLONEDDS)

  # Two processes for every (this process, peer) pair of backends:
  # test_multiprocess (Cyclone/Cyclone), test_multiprocess_fastdds,
  # test_crossvendor_cyclonedds_fastdds and test_crossvendor_fastdds_cyclonedds.
  foreach(backend IN LISTS MANTIS_RMW_TEST_BACKENDS)
    foreach(peer IN LISTS MANTIS_RMW_TEST_BACKENDS)
      if(backend STREQUAL peer AND backend STREQUAL "cyclonedds")
        set(name test_multiprocess)
      elseif(backend STREQUAL peer)
        set(name test_multiprocess_${backend})
      else()
        set(name test_crossvendor_${backend}_${peer})
      endif()
      mantis_add_gtest(${name} test/test_multiprocess.cpp test/test_support.cpp LIBS mantis_rmw TIMEOUT 120)
      target_compile_definitions(${name} PRIVATE
        MANTIS_RMW_TEST_PEER="$<TARGET_FILE:mantis_rmw_test_peer>"
        MANTIS_RMW_TEST_BACKEND="${backend}"
        MANTIS_RMW_TEST_PEER_BACKEND="${peer}")
      add_dependencies(${name} mantis_rmw_test_peer mantis_rmw_${backend} mantis_rmw_${peer})
    endforeach()
  endforeach()

  # Interop with a plain Cyclone DDS application using an idlc-generated type.
  idlc_generate(TARGET mantis_rmw_interop_types FILES test/interop_types.idl)
  mantis_add_gtest(test_interop test/test_interop.cpp test/test_support.cpp
    LIBS mantis_rmw mantis_rmw_interop_types CycloneDDS::ddsc TIMEOUT 60)
  add_dependencies(test_interop mantis_rmw_cyclonedds)
endif()
