# Google Benchmark binaries: one per module, benchmarks/bench_<module>.cpp -> build/benchmarks/bench_<module>.
find_package(benchmark REQUIRED)
file(GLOB _benches "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
list(SORT _benches)
foreach(_src ${_benches})
  get_filename_component(_name "${_src}" NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE proxima::proxima proxima_warnings proxima_native benchmark::benchmark)
  target_include_directories(${_name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_compile_definitions(${_name} PRIVATE PROXIMA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              PROXIMA_ROBOTS_DIR="${PROXIMA_ROBOTS_DIR}")
  set_target_properties(${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
endforeach()
# solver_convergence: the SQP's and IPOPT's iteration histories on bench_solver's NLP, as CSV.
add_executable(solver_convergence solver_convergence.cpp)
target_link_libraries(solver_convergence PRIVATE proxima::proxima proxima_warnings proxima_native)
target_include_directories(solver_convergence PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
set_target_properties(solver_convergence PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}")
# docs/figures/solver_convergence.png from it, with Debian's python3 (matplotlib is installed for it only).
# Optional, never part of the test suite: `cmake --build build --target solver_figures`.
find_program(PROXIMA_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
set(_solver_fig_mpl 1)
if(PROXIMA_SYSTEM_PYTHON)
  execute_process(COMMAND ${PROXIMA_SYSTEM_PYTHON} -c "import matplotlib"
                  RESULT_VARIABLE _solver_fig_mpl OUTPUT_QUIET ERROR_QUIET)
endif()
if(_solver_fig_mpl EQUAL 0)
  add_custom_target(solver_figures
    COMMAND solver_convergence > "${CMAKE_CURRENT_BINARY_DIR}/solver_convergence.csv"
    COMMAND ${PROXIMA_SYSTEM_PYTHON} "${PROJECT_SOURCE_DIR}/examples/plot/solver_figures.py"
            --csv "${CMAKE_CURRENT_BINARY_DIR}/solver_convergence.csv" --out "${PROJECT_SOURCE_DIR}/docs/figures"
    DEPENDS solver_convergence
    COMMENT "Solving the benchmark NLP with the SQP and IPOPT, drawing docs/figures/solver_convergence.png")
else()
  add_custom_target(solver_figures
    COMMAND ${CMAKE_COMMAND} -E echo
            "solver_figures skipped: /usr/bin/python3 with matplotlib not found (apt-get install python3-matplotlib)"
    VERBATIM)
endif()
# Extra link dependencies of individual benchmarks (e.g. IPOPT) go in benchmarks/extra.cmake.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake")
  include("${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake")
endif()
