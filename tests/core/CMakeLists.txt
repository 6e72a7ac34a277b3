proxima_add_test(test_core test_core.cpp test_thread_pool.cpp test_json.cpp)
proxima_add_test(test_heap test_heap.cpp)
