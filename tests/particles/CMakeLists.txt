add_executable(test_particles
  collision_model_test.cpp
  hard_sphere_events_test.cpp
  neighbour_search_test.cpp
  lubrication_test.cpp
  resistance_functions_test.cpp
  implicit_lubrication_test.cpp
  velocity_update_test.cpp
  body_contact_test.cpp
  equations_of_motion_test.cpp
  bed_generator_test.cpp
  benchmark_test.cpp)
target_link_libraries(test_particles PRIVATE lbmix::particles GTest::gtest_main lbmix_options)
# The reference CSVs of validation/reference/ (written by the Python reference implementation).
target_compile_definitions(test_particles PRIVATE LBMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_particles PROPERTIES LABELS particles DISCOVERY_TIMEOUT 60)
