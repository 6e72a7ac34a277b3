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

# urdf2hpp on small URDFs (tests/robots/urdf2hpp/): a valid one converts; each broken one fails with a
# message naming the file and what is wrong (from urdfdom, which reads the URDF, or from urdf2hpp).
if(TARGET urdf2hpp)
  set(_toy "${CMAKE_CURRENT_SOURCE_DIR}/urdf2hpp")
  set(_toy_args --data-root ${_toy} --srdf toy.srdf --name toy --rf base --lf base --rh l1 --lh l1)
  add_test(NAME robots.urdf2hpp_converts_toy
           COMMAND urdf2hpp ${_toy_args} --urdf toy.urdf --out ${CMAKE_CURRENT_BINARY_DIR}/toy.hpp)
  # <file stem> <expected message (regular expression)>
  set(_cases
      missing "cannot read URDF '[^']*/missing[.]urdf': cannot open the file"
      not_xml "cannot read URDF '[^']*/not_xml[.]urdf': "
      not_utf8 "cannot read URDF '[^']*/not_utf8[.]urdf': byte [0-9]+ is not valid UTF-8"
      revolute_without_limit "cannot read URDF '[^']*/revolute_without_limit[.]urdf': urdfdom: .*j1.*limits"
      unconnected_link "cannot read URDF '[^']*/unconnected_link[.]urdf': urdfdom: .*root.*lonely"
      missing_child "cannot read URDF '[^']*/missing_child[.]urdf': urdfdom: .*l1.*j1"
      prismatic "URDF '[^']*/prismatic[.]urdf': joint 'j1': joint type 'prismatic' is not supported"
      mimic "URDF '[^']*/mimic[.]urdf': joint 'j1': mimic joints are not supported"
      link_without_name "[^']*/link_without_name[.]urdf:4: <link> without a name attribute"
      unmapped_package "URDF '[^']*/unmapped_package[.]urdf': link 'l1': mesh 'package://toy_description/[^']*': no --package mapping"
      no_surface "body 'l1': its collision geometry has no surface")
  while(_cases)
    list(POP_FRONT _cases _stem _expected)
    add_test(NAME robots.urdf2hpp_rejects_${_stem}
             COMMAND urdf2hpp ${_toy_args} --urdf ${_stem}.urdf --out ${CMAKE_CURRENT_BINARY_DIR}/${_stem}.hpp)
    # urdf2hpp prints such a message only when it fails (and then exits with 1).
    set_tests_properties(robots.urdf2hpp_rejects_${_stem} PROPERTIES PASS_REGULAR_EXPRESSION "${_expected}")
  endwhile()
endif()
