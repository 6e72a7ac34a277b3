# Extra link dependencies of individual benchmarks (included by benchmarks/CMakeLists.txt).
# bench_solver compares SqpSolver with IPOPT when IPOPT was found (proxima::ipopt defines PROXIMA_HAVE_IPOPT).
if(TARGET proxima::ipopt AND TARGET bench_solver)
  target_link_libraries(bench_solver PRIVATE proxima::ipopt)
endif()
