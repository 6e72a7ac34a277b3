proxima_add_test(test_core test_core.cpp)
proxima_add_test(test_thread_pool test_thread_pool.cpp)
proxima_add_test(test_json test_json.cpp)
