# Unit tests of libcoupling (label `coupling`); they link only lbmix::coupling (design.md rule).
add_executable(test_coupling
  benchmarks_test.cpp
  case_config_test.cpp
  config_test.cpp
  octet_test.cpp
  output_test.cpp
  progress_timers_test.cpp
  reference_test.cpp
  restart_test.cpp
  step_test.cpp
  tank_diagnostics_test.cpp
  units_test.cpp)
target_link_libraries(test_coupling PRIVATE lbmix::coupling GTest::gtest_main lbmix_options)
# octet_test.cpp holds a private header of the library (its eight-lane sums) to a scalar model;
# octet_avx2_test.cpp does the same for the 256-bit form, built without AVX-512 where the compiler
# can be told so (on an AVX-512 machine both forms are then tested).
target_include_directories(test_coupling PRIVATE ${PROJECT_SOURCE_DIR}/coupling/src/step)
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-mno-avx512f LBMIX_HAS_NO_AVX512F_FLAG)
if(LBMIX_HAS_NO_AVX512F_FLAG)
  target_sources(test_coupling PRIVATE octet_avx2_test.cpp)
  set_source_files_properties(octet_avx2_test.cpp PROPERTIES COMPILE_OPTIONS -mno-avx512f)
endif()
# The reference CSVs are checked against the C++ tables.
target_compile_definitions(test_coupling PRIVATE LBMIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_coupling PROPERTIES LABELS coupling DISCOVERY_TIMEOUT 60)

# The step's allocations, counted by a replaced operator new: a binary of its own, so that the
# replacement touches no other test.
add_executable(test_coupling_alloc allocation_test.cpp)
target_link_libraries(test_coupling_alloc PRIVATE lbmix::coupling GTest::gtest_main lbmix_options)
gtest_discover_tests(test_coupling_alloc PROPERTIES LABELS coupling DISCOVERY_TIMEOUT 60)
