lbmix_add_library(ibm
  SOURCES src/grid.cpp src/kernel.cpp src/markers.cpp src/rigid_bodies.cpp src/sphere_surface.cpp
          src/transfer.cpp src/direct_forcing.cpp src/benchmark.cpp src/pitched_blade_turbine.cpp
          src/marker_spacing.cpp src/block_forcing.cpp
  PUBLIC_DEPS OpenMP::OpenMP_CXX)
# The stencil weights of the block forcing are computed in a vector loop, which a square root that
# may set errno keeps scalar (nothing in lbmix reads errno; the values are the same). Without
# AVX-512's masked square root the loop also needs -fno-trapping-math: GCC splits the clipped
# root, sqrt(x > 0 ? x : 0), into a branch per marker (sqrt(0) folded), and may not take a root
# of the other lanes unconditionally where it could raise the invalid flag (nothing in lbmix reads
# the flags either; the roots round as the scalar ones: the same values). On Zen 3 (AVX2) the
# scalar loop had taken a sixth of the sweeps' time.
# Its sweeps work on GCC vector types (a node's 4 components) through lambdas local to the file;
# without -march to match them GCC notes an ABI change for passing such vectors, which never cross a
# call boundary of the library (-Wno-psabi).
set_source_files_properties(src/block_forcing.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math;-Wno-psabi")
