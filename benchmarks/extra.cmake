# Extra link dependencies of individual benchmarks (included by benchmarks/CMakeLists.txt).
# bench_solver compares SqpSolver with IPOPT when IPOPT was found (proxima::ipopt defines PROXIMA_HAVE_IPOPT).
# solver_convergence adds IPOPT's history to its own in the same case.
if(TARGET proxima::ipopt AND TARGET bench_solver)
  target_link_libraries(bench_solver PRIVATE proxima::ipopt)
  target_link_libraries(solver_convergence PRIVATE proxima::ipopt)
endif()
if(TARGET proxima::ipopt AND TARGET bench_ocp)
  target_link_libraries(bench_ocp PRIVATE proxima::ipopt)
endif()
