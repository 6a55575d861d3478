add_executable(test_ibm
  kernel_test.cpp transfer_test.cpp sphere_surface_test.cpp rigid_bodies_test.cpp direct_forcing_test.cpp
  determinism_test.cpp pitched_blade_turbine_test.cpp block_forcing_test.cpp benchmark_test.cpp)
target_link_libraries(test_ibm PRIVATE lbmix::ibm GTest::gtest_main lbmix_options)
gtest_discover_tests(test_ibm PROPERTIES LABELS ibm DISCOVERY_TIMEOUT 60)
