proxima_add_test(test_time_grid test_time_grid.cpp)
proxima_add_test(test_stage test_stage.cpp)
proxima_add_test(test_problem test_problem.cpp TIMEOUT 600)
proxima_add_test(test_bad_inputs test_bad_inputs.cpp)
