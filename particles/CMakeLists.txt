lbmix_add_library(particles
  SOURCES
    src/sphere_set.cpp
    src/neighbour_search.cpp
    src/collision_model.cpp
    src/hard_sphere_events.cpp
    src/equations_of_motion.cpp
    src/lubrication.cpp
    src/near_contact.cpp
    src/implicit_lubrication.cpp
    src/resistance_functions.cpp
    src/velocity_update.cpp
    src/placement.cpp
    src/bed_generator.cpp
    src/benchmark.cpp
  PUBLIC_DEPS Eigen3::Eigen OpenMP::OpenMP_CXX)
