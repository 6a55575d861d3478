lbmix_add_library(lbm
  SOURCES src/aligned_buffer.cpp src/config.cpp src/lattice.cpp src/memory_bandwidth.cpp src/benchmark.cpp
          src/prefetch_tuner.cpp
  PUBLIC_DEPS OpenMP::OpenMP_CXX
  PRIVATE_DEPS fmt::fmt)
# The u* sampling works on GCC vector types (8 cells) through lambdas local to the file; without
# -march to match them GCC notes an ABI change for passing such vectors, which never cross a call
# boundary of the library (all inlined, none exported).
set_source_files_properties(src/lattice.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
