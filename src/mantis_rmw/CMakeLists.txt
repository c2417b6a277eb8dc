cmake_minimum_required(VERSION 3.16)
project(mantis_rmw C CXX)

find_package(mantis_cmake REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(tinyxml2 REQUIRED)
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
  src/security.cpp
  src/loader.cpp
  src/cyclonedds/config.cpp)
add_library(mantis_rmw::mantis_rmw ALIAS mantis_rmw)
mantis_target_defaults(mantis_rmw)
target_include_directories(mantis_rmw PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_rmw PRIVATE ${CMAKE_DL_LIBS} OpenSSL::Crypto)

# ---- DDS Security keystore (SROS2 layout) and the `mantis security` verb ----
add_library(mantis_rmw_keystore SHARED src/keystore.cpp)
add_library(mantis_rmw::mantis_rmw_keystore ALIAS mantis_rmw_keystore)
mantis_target_defaults(mantis_rmw_keystore)
target_include_directories(mantis_rmw_keystore PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(mantis_rmw_keystore PRIVATE OpenSSL::Crypto tinyxml2::tinyxml2)
add_executable(mantis-security tools/mantis_security.cpp)
mantis_target_defaults(mantis-security)
target_link_libraries(mantis-security PRIVATE mantis_rmw_keystore CLI11::CLI11)
set_target_properties(mantis-security PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
mantis_install_verb(mantis-security)

# ---- Cyclone DDS plugin, loaded with dlopen ----
add_library(mantis_rmw_cyclonedds MODULE
  src/cyclonedds/cyclonedds.cpp
  src/cyclonedds/opaque_type.cpp
  src/cyclonedds/sample_buffer.cpp
  src/cyclonedds/write_batching.cpp)
mantis_target_defaults(mantis_rmw_cyclonedds)
set_target_properties(mantis_rmw_cyclonedds PROPERTIES
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(mantis_rmw_cyclonedds PRIVATE mantis_rmw CycloneDDS::ddsc)
# Cyclone's DDS Security plugins; Debian keeps them in libddsc0debian/, outside
# the loader's search path, so the plugin passes their full paths.
find_library(MANTIS_CYCLONE_SECURITY_AUTH dds_security_auth
  PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian)
if(MANTIS_CYCLONE_SECURITY_AUTH)
  get_filename_component(MANTIS_CYCLONE_SECURITY_DIR ${MANTIS_CYCLONE_SECURITY_AUTH} DIRECTORY)
else()
  set(MANTIS_CYCLONE_SECURITY_DIR "")
  message(WARNING "Cyclone DDS security plugins (libdds_security_auth.so) not found: secured Cyclone participants will fail to start")
endif()
target_compile_definitions(mantis_rmw_cyclonedds PRIVATE MANTIS_CYCLONE_SECURITY_DIR="${MANTIS_CYCLONE_SECURITY_DIR}")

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
set(MANTIS_RMW_IMPLEMENTATIONS cyclonedds)
if(MANTIS_RMW_BUILD_FASTDDS)
  list(APPEND MANTIS_RMW_IMPLEMENTATIONS fastdds)
endif()
include(CMakePackageConfigHelpers)
set_target_properties(mantis_rmw PROPERTIES INSTALL_RPATH "$ORIGIN")
set_target_properties(mantis_rmw_cyclonedds PROPERTIES INSTALL_RPATH "$ORIGIN")
set_target_properties(mantis_rmw_keystore PROPERTIES INSTALL_RPATH "$ORIGIN")
install(TARGETS mantis_rmw mantis_rmw_keystore EXPORT mantis_rmwTargets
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
  # The Cyclone plugin's sample-buffer allocator, compiled in (the plugin is a MODULE).
  mantis_add_gtest(test_sample_buffer test/test_sample_buffer.cpp src/cyclonedds/sample_buffer.cpp TIMEOUT 30)
  target_include_directories(test_sample_buffer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/cyclonedds)
  add_executable(mantis_rmw_test_peer test/test_peer.cpp test/test_support.cpp)
  mantis_target_defaults(mantis_rmw_test_peer)
  target_link_libraries(mantis_rmw_test_peer PRIVATE mantis_rmw)

  add_executable(mantis_rmw_security_peer test/security_peer.cpp)
  mantis_target_defaults(mantis_rmw_security_peer)
  target_link_libraries(mantis_rmw_security_peer PRIVATE mantis_rmw)
  add_dependencies(mantis_rmw_security_peer mantis_rmw_cyclonedds)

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

  # DDS Security end to end (processes configured by MANTIS_SECURITY_*).
  mantis_add_gtest(test_security test/test_security.cpp test/test_support.cpp
    LIBS mantis_rmw mantis_rmw_keystore TIMEOUT 240)
  target_compile_definitions(test_security PRIVATE
    MANTIS_RMW_SECURITY_PEER="$<TARGET_FILE:mantis_rmw_security_peer>")
  add_dependencies(test_security mantis_rmw_security_peer mantis_rmw_cyclonedds)
  if(MANTIS_RMW_BUILD_FASTDDS)
    target_compile_definitions(test_security PRIVATE MANTIS_RMW_TEST_FASTDDS)
    add_dependencies(test_security mantis_rmw_fastdds)
  endif()

  # Several hosts: two network namespaces joined by veth (root; skipped otherwise).
  add_test(NAME test_multi_host COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/multi_host_test.sh
    $<TARGET_FILE:mantis_rmw_security_peer> ${MANTIS_RMW_TEST_BACKENDS})
  set_tests_properties(test_multi_host PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

  # Interop with a plain Cyclone DDS application using an idlc-generated type.
  idlc_generate(TARGET mantis_rmw_interop_types FILES test/interop_types.idl)
  mantis_add_gtest(test_interop test/test_interop.cpp test/test_support.cpp
    LIBS mantis_rmw mantis_rmw_interop_types CycloneDDS::ddsc TIMEOUT 60)
  add_dependencies(test_interop mantis_rmw_cyclonedds)
endif()
