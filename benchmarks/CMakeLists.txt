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
# Extra link dependencies of individual benchmarks (e.g. IPOPT) go in benchmarks/extra.cmake.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake")
  include("${CMAKE_CURRENT_SOURCE_DIR}/extra.cmake")
endif()
