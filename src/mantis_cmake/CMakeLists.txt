cmake_minimum_required(VERSION 3.16)
project(mantis_cmake NONE)

include(CMakePackageConfigHelpers)
install(FILES cmake/MantisConventions.cmake DESTINATION share/mantis_cmake/cmake)
configure_package_config_file(cmake/mantis_cmakeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/mantis_cmakeConfig.cmake
  INSTALL_DESTINATION share/mantis_cmake/cmake)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mantis_cmakeConfig.cmake DESTINATION share/mantis_cmake/cmake)
