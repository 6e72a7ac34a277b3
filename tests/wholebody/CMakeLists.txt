# The whole-body check: inverse kinematics (NLopt) and the tracking of a plan.
proxima_add_test(test_wholebody test_ik.cpp test_track.cpp)
