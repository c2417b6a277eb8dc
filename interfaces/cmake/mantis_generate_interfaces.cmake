# mantis_generate_interfaces(<out_var_sources> <out_var_include_dir>
#                            ROOT <dir with pkg/msg, pkg/srv> OUT <build dir>)
#
# Runs the Mantis interface generator (Python 3, standard library only) at build time.
# Returns the generated C++ sources and the include directory of the generated headers.
# The list of outputs is taken from the generator at configure time; adding a .msg file
# re-runs CMake (CONFIGURE_DEPENDS).
function(mantis_generate_interfaces out_sources out_include)
  cmake_parse_arguments(ARG "" "ROOT;OUT;GENERATOR" "" ${ARGN})
  if(NOT ARG_GENERATOR)
    set(ARG_GENERATOR "${MANTIS_IDL_GENERATOR}")
  endif()
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  file(GLOB_RECURSE _defs CONFIGURE_DEPENDS "${ARG_ROOT}/*/msg/*.msg" "${ARG_ROOT}/*/srv/*.srv")
  # The list of outputs comes from the generator: re-run CMake when it changes.
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ARG_GENERATOR})
  execute_process(
    COMMAND ${Python3_EXECUTABLE} ${ARG_GENERATOR} --root ${ARG_ROOT} --out ${ARG_OUT} --list-outputs
    OUTPUT_VARIABLE _outputs RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "mantis_generate_interfaces: generator failed:\n${_err}")
  endif()
  string(REPLACE "\n" ";" _outputs "${_outputs}")
  list(FILTER _outputs EXCLUDE REGEX "^$")
  set(_sources ${_outputs})
  list(FILTER _sources INCLUDE REGEX "\\.cpp$")
  add_custom_command(
    OUTPUT ${_outputs}
    COMMAND ${Python3_EXECUTABLE} ${ARG_GENERATOR} --root ${ARG_ROOT} --out ${ARG_OUT}
    DEPENDS ${_defs} ${ARG_GENERATOR}
    COMMENT "Generating C++ for ROS 2 interfaces in ${ARG_ROOT}"
    VERBATIM)
  set(${out_sources} ${_sources} PARENT_SCOPE)
  set(${out_include} "${ARG_OUT}/include" PARENT_SCOPE)
endfunction()
