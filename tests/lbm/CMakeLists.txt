add_executable(test_lbm aa_pattern_test.cpp aligned_buffer_test.cpp channel_flow_test.cpp taylor_green_test.cpp conservation_test.cpp
                        config_test.cpp velocity_sample_test.cpp row_invariance_test.cpp prefetch_tuner_test.cpp
                        benchmark_test.cpp)
target_link_libraries(test_lbm PRIVATE lbmix::lbm GTest::gtest_main lbmix_options)
gtest_discover_tests(test_lbm PROPERTIES LABELS lbm DISCOVERY_TIMEOUT 60)
