# The shipped robot headers are urdf2hpp's output: regenerating them gives the same files.
if(TARGET urdf2hpp AND PROXIMA_HAVE_ROBOTS)
  include(${PROJECT_SOURCE_DIR}/examples/urdf2hpp/robots.cmake)
  foreach(_robot talos hrp2)
    string(TOUPPER ${_robot} _R)
    set(_out "${CMAKE_CURRENT_BINARY_DIR}/${_robot}.hpp")
    add_test(NAME robots.urdf2hpp_generates_${_robot}
             COMMAND urdf2hpp --data-root ${PROXIMA_ROBOTS_DIR} ${PROXIMA_${_R}_URDF2HPP_ARGS} --out ${_out})
    set_tests_properties(robots.urdf2hpp_generates_${_robot} PROPERTIES FIXTURES_SETUP ${_robot}_generated)
    add_test(NAME robots.${_robot}_header_is_urdf2hpp_output
             COMMAND ${CMAKE_COMMAND} -E compare_files ${_out}
                     ${PROJECT_SOURCE_DIR}/include/proxima/robots/${_robot}.hpp)
    set_tests_properties(robots.${_robot}_header_is_urdf2hpp_output PROPERTIES FIXTURES_REQUIRED ${_robot}_generated)
  endforeach()
endif()
