cmake_minimum_required(VERSION 3.16)
project(mantis_system_tests CXX)

find_package(mantis_cmake REQUIRED)
find_package(mantis_sim REQUIRED)
find_package(mantis_scanner REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(CLI11 REQUIRED)

add_library(mantis_desk_scan STATIC src/desk_scan.cpp)
mantis_target_defaults(mantis_desk_scan)
target_include_directories(mantis_desk_scan PUBLIC src)
target_link_libraries(mantis_desk_scan PUBLIC mantis_sim::mantis_sim mantis_scanner::mantis_scanner
  ${OpenCV_LIBS})

add_executable(mantis-scan-demo src/scan_demo_main.cpp)
mantis_target_defaults(mantis-scan-demo)
target_link_libraries(mantis-scan-demo PRIVATE mantis_desk_scan CLI11::CLI11)
mantis_install_verb(mantis-scan-demo)

if(BUILD_TESTING)
  mantis_add_gtest(test_sim_scanner test/test_sim_scanner.cpp LIBS mantis_desk_scan TIMEOUT 300)
  target_compile_definitions(test_sim_scanner PRIVATE
    MANTIS_DEFAULT_WORLD="${MANTIS_WORKSPACE_ROOT}/config/worlds/office4.yaml")
endif()
