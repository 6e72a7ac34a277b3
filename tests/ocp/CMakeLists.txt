# One executable for the module, compiled as one translation unit (a unity build): the OCP, the solver,
# the planner and both robot models are compiled once instead of once per file.
proxima_add_test(test_ocp test_time_grid.cpp test_stage.cpp test_problem.cpp test_floor.cpp test_bad_inputs.cpp TIMEOUT 600)
