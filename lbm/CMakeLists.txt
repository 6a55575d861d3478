lbmix_add_library(lbm
  SOURCES src/config.cpp src/lattice.cpp src/memory_bandwidth.cpp src/benchmark.cpp
  PUBLIC_DEPS OpenMP::OpenMP_CXX
  PRIVATE_DEPS fmt::fmt)
