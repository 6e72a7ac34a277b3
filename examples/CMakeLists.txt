# Examples and tools. Binaries land in build/examples/.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
find_package(CLI11 CONFIG REQUIRED)

# proxima_add_example(<name> [PORTABLE] <source>...): PORTABLE builds for the baseline ISA (no
# -march=native), so that the results do not depend on the CPU (learn_proxy, whose output is shipped).
function(proxima_add_example name)
  cmake_parse_arguments(ARG "PORTABLE" "" "" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE proxima::proxima proxima_warnings CLI11::CLI11)
  if(NOT ARG_PORTABLE)
    target_link_libraries(${name} PRIVATE proxima_native)
  endif()
  target_compile_definitions(${name} PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}")
endfunction()

# --- urdf2hpp: robot headers from URDF + SRDF ------------------------------------------------------
# URDF through urdfdom (liburdfdom-dev), SRDF through tinyxml2 (libtinyxml2-dev). Only urdf2hpp links
# them: proxima::proxima does not depend on either.
find_package(urdfdom CONFIG QUIET)
find_package(tinyxml2 CONFIG QUIET)
if(TARGET urdfdom::urdfdom_model AND TARGET tinyxml2::tinyxml2)
  proxima_add_example(urdf2hpp urdf2hpp/urdf2hpp.cpp)
  target_link_libraries(urdf2hpp PRIVATE urdfdom::urdfdom_model tinyxml2::tinyxml2)
  include(urdf2hpp/robots.cmake)
  # Rewrites include/proxima/robots/{talos,hrp2}.hpp from the robot data folder.
  add_custom_target(regenerate_robots
    COMMAND urdf2hpp --data-root ${PROXIMA_ROBOTS_DIR} ${PROXIMA_TALOS_URDF2HPP_ARGS}
            --out ${PROJECT_SOURCE_DIR}/include/proxima/robots/talos.hpp
    COMMAND urdf2hpp --data-root ${PROXIMA_ROBOTS_DIR} ${PROXIMA_HRP2_URDF2HPP_ARGS}
            --out ${PROJECT_SOURCE_DIR}/include/proxima/robots/hrp2.hpp
    COMMENT "Regenerating the robot headers from ${PROXIMA_ROBOTS_DIR}" VERBATIM)
else()
  message(WARNING "urdfdom or tinyxml2 not found: urdf2hpp is not built "
                  "(apt-get install liburdfdom-dev libtinyxml2-dev)")
endif()

proxima_add_example(kinematics_demo kinematics_demo.cpp)
# The paper's three experiments (docs/ocp.md): thin mains over ocp/planner.hpp and the command line of
# stairs/stairs_main.cpp, compiled once into stairs_cli.
add_library(stairs_cli STATIC stairs/stairs_main.cpp stairs/stairs_check_hrp2.cpp stairs/stairs_check_talos.cpp)
target_link_libraries(stairs_cli PRIVATE proxima::proxima proxima_warnings proxima_native CLI11::CLI11)
target_include_directories(stairs_cli PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_compile_definitions(stairs_cli PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
foreach(_example stairs_hrp2 stairs_hrp2_handrail stairs_talos_handrail)
  proxima_add_example(${_example} ${_example}.cpp)
  target_link_libraries(${_example} PRIVATE stairs_cli)
endforeach()
# The randomized scenario campaign (docs/reliability.md#campaign; tests/e2e runs it and checks its file).
proxima_add_example(stairs_campaign stairs_campaign.cpp)
proxima_add_example(solve_hs71 solve_hs71.cpp)  # the NLP solver in one file (docs/solver.md#api)

# --- learn_proxy: the learned CoM proxies (docs/learning.md) and their figures ---------------------
proxima_add_example(learn_proxy PORTABLE learn_proxy.cpp)
find_package(Qhull CONFIG REQUIRED)  # the convex-hull proxy (density/hull_fit.hpp); Debian libqhull-dev
target_link_libraries(learn_proxy PRIVATE Qhull::qhull_r)
# One timed EM fit, the benchmarks' tool (benchmarks/compare_sklearn.py): built with the benchmarks.
if(PROXIMA_BUILD_BENCHMARKS)
  proxima_add_example(fit_gmm PORTABLE learn_proxy/fit_gmm.cpp)
endif()
# Figures of docs/learning.md (paper's Figs. 2-4): runs learn_proxy for both robots into the build tree,
# then examples/plot/learning_figures.py with Debian's python3 (matplotlib is installed for it only).
# Optional, never part of the test suite: `cmake --build build --target learning_figures`.
find_program(PROXIMA_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_learning_out "${CMAKE_BINARY_DIR}/learning")
set(_have_matplotlib OFF)
if(PROXIMA_SYSTEM_PYTHON)
  execute_process(COMMAND ${PROXIMA_SYSTEM_PYTHON} -c "import matplotlib, numpy"
                  RESULT_VARIABLE _mpl_rc OUTPUT_QUIET ERROR_QUIET)
  if(_mpl_rc EQUAL 0)
    set(_have_matplotlib ON)
  endif()
endif()
if(_have_matplotlib)
  # The default runs (what data/ ships), then narrower KDE bandwidths for the sensitivity figure.
  set(_fig_commands)
  set(_sensitivity)
  foreach(_robot talos hrp2)
    list(APPEND _fig_commands COMMAND learn_proxy --robot ${_robot} --out ${_learning_out}/${_robot} --quiet)
    foreach(_h 0.03 0.015)
      list(APPEND _fig_commands COMMAND learn_proxy --robot ${_robot} --bandwidth ${_h}
                                        --out ${_learning_out}/${_robot}_h${_h} --quiet)
      list(APPEND _sensitivity "${_robot}:given=${_learning_out}/${_robot}_h${_h}")
    endforeach()
  endforeach()
  add_custom_target(learning_figures
    ${_fig_commands}
    COMMAND ${PROXIMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot/learning_figures.py
            --talos ${_learning_out}/talos --hrp2 ${_learning_out}/hrp2 --out ${PROJECT_SOURCE_DIR}/docs/figures
            --sensitivity ${_sensitivity}
    DEPENDS learn_proxy
    COMMENT "Learning the proxies (6 runs, a few minutes) and drawing docs/figures/*.png"
    VERBATIM)
else()
  add_custom_target(learning_figures
    COMMAND ${CMAKE_COMMAND} -E echo
            "learning_figures skipped: /usr/bin/python3 with matplotlib and numpy not found (apt-get install python3-matplotlib)"
    VERBATIM)
endif()

# --- Figures of docs/results.md (paper's Figs. 5-8) ------------------------------------------------
# Runs the three stairs examples with every proxy (whole-body check included) into the build tree,
# places the robot's capsules at snapshot instants of the gmm plans (wholebody_frames), then
# examples/plot/result_figures.py. Optional, never part of the test suite (about 5 minutes on the Zen 5 host:
# the runs are sequential, the slowest checks 25-55 s each): `cmake --build build --target result_figures`.
proxima_add_example(wholebody_frames plot/wholebody_frames.cpp)
set_target_properties(wholebody_frames PROPERTIES EXCLUDE_FROM_ALL ON)  # built by result_figures only
if(_have_matplotlib)
  set(_results_out "${CMAKE_BINARY_DIR}/results")
  set(_result_commands)
  foreach(_example stairs_hrp2 stairs_hrp2_handrail stairs_talos_handrail)
    foreach(_proxy gmm none box hull)
      list(APPEND _result_commands COMMAND ${_example} --quiet --proxy ${_proxy}
                                           --out ${_results_out}/${_example}/${_proxy})
    endforeach()
    list(APPEND _result_commands COMMAND wholebody_frames --dir ${_results_out}/${_example}/gmm --every 2.0)
  endforeach()
  add_custom_target(result_figures
    ${_result_commands}
    COMMAND ${PROXIMA_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/plot/result_figures.py
            --runs ${_results_out} --data ${PROJECT_SOURCE_DIR}/data
            --scenarios ${CMAKE_CURRENT_SOURCE_DIR}/scenarios --out ${PROJECT_SOURCE_DIR}/docs/figures
    DEPENDS stairs_hrp2 stairs_hrp2_handrail stairs_talos_handrail wholebody_frames
    COMMENT "Planning and checking the three experiments with every proxy, drawing docs/figures/*.png"
    VERBATIM)
else()
  add_custom_target(result_figures
    COMMAND ${CMAKE_COMMAND} -E echo
            "result_figures skipped: /usr/bin/python3 with matplotlib and numpy not found (apt-get install python3-matplotlib)"
    VERBATIM)
endif()
