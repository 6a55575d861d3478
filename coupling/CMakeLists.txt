# libcoupling: joins lbm, ibm and particles. In parts (design.md):
#   step/       the system state and the staged time step
#   run/        the run driver (loop, progress, checkpoints, observers), timers, output observer
#   io/         configuration (TOML), units, HDF5/XDMF/JSON output, checkpoints, output folder
#   scenarios/  setup functions on the driver: box (`run`), settling, calibration, references
lbmix_add_library(coupling
  SOURCES
    src/errors.cpp
    src/version.cpp
    src/io/checkpoint.cpp
    src/io/config.cpp
    src/io/flat_json.cpp
    src/io/h5.cpp
    src/io/output.cpp
    src/io/output_folder.cpp
    src/io/units.cpp
    src/io/xdmf.cpp
    src/run/driver.cpp
    src/run/output_observer.cpp
    src/run/progress.cpp
    src/run/timers.cpp
    src/step/stages.cpp
    src/step/state_checkpoint.cpp
    src/step/system_state.cpp
    src/step/time_step.cpp
    src/scenarios/benchmarks.cpp
    src/scenarios/box.cpp
    src/scenarios/calibration.cpp
    src/scenarios/case_config.cpp
    src/scenarios/radius_calibration.cpp
    src/scenarios/reference.cpp
    src/scenarios/settling.cpp
    src/scenarios/tank.cpp
    src/scenarios/tank_diagnostics.cpp
  # HDF5 is public: h5.hpp exposes hid_t so that scenarios can add datasets of their own.
  PUBLIC_DEPS lbmix::lbm lbmix::ibm lbmix::particles fmt::fmt HDF5::HDF5
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
target_compile_definitions(lbmix_coupling PRIVATE
  LBMIX_VERSION="${PROJECT_VERSION}" LBMIX_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")
# The default case of `lbmix bench coupled` (the dense periodic box of the speed issue), built in so
# that the benchmark does not depend on the working folder.
file(READ ${PROJECT_SOURCE_DIR}/validation/cases/dense_periodic_box.toml LBMIX_DENSE_BOX_CASE)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/src/scenarios/dense_box_case.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/dense_box_case.hpp @ONLY)
target_include_directories(lbmix_coupling PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
