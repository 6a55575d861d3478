lbmix_add_library(ibm
  SOURCES src/grid.cpp src/kernel.cpp src/markers.cpp src/rigid_bodies.cpp src/sphere_surface.cpp
          src/transfer.cpp src/direct_forcing.cpp src/benchmark.cpp src/pitched_blade_turbine.cpp
          src/marker_spacing.cpp src/block_forcing.cpp
  PUBLIC_DEPS OpenMP::OpenMP_CXX)
# The stencil weights of the block forcing are computed in a vector loop, which a square root that
# may set errno keeps scalar (nothing in lbmix reads errno; the values are the same).
# Its sweeps work on GCC vector types (a node's 4 components) through lambdas local to the file;
# without -march to match them GCC notes an ABI change for passing such vectors, which never cross a
# call boundary of the library (-Wno-psabi).
set_source_files_properties(src/block_forcing.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-Wno-psabi")
