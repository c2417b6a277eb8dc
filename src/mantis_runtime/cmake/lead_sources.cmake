# Pure (node-independent) parts of mantis_runtime: parameter values and files, the TF
# buffer and the message synchronisers. Included by CMakeLists.txt.
set(MANTIS_RUNTIME_LEAD_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/../src/lead/parameter_value.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/lead/parameter_yaml.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../src/lead/tf_buffer.cpp)

# Link dependencies of the sources above (yaml-cpp, Eigen): call on the library target.
function(mantis_runtime_lead_link target)
  find_package(yaml-cpp REQUIRED)
  find_package(Eigen3 REQUIRED NO_MODULE)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen PRIVATE yaml-cpp)
endfunction()

function(mantis_runtime_lead_tests target)
  set(_dir ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/../test/lead)
  mantis_add_gtest(test_parameter_value ${_dir}/test_parameter_value.cpp LIBS ${target})
  mantis_add_gtest(test_parameter_yaml ${_dir}/test_parameter_yaml.cpp LIBS ${target})
  mantis_add_gtest(test_tf_buffer ${_dir}/test_tf_buffer.cpp LIBS ${target})
  mantis_add_gtest(test_synchronizer ${_dir}/test_synchronizer.cpp LIBS ${target})
endfunction()
