# libcoupling: units, configuration, output (HDF5/XDMF/JSON, checkpoints), progress and timers,
# validation references, and the time step that joins lbm, ibm and particles.
lbmix_add_library(coupling
  SOURCES
    src/io/checkpoint.cpp
    src/io/config.cpp
    src/errors.cpp
    src/io/flat_json.cpp
    src/io/h5.cpp
    src/io/output.cpp
    src/io/output_folder.cpp
    src/run/progress.cpp
    src/scenarios/reference.cpp
    src/step/suspension.cpp
    src/scenarios/calibration.cpp
    src/scenarios/case_config.cpp
    src/scenarios/run_output.cpp
    src/scenarios/settling.cpp
    src/run/timers.cpp
    src/io/units.cpp
    src/version.cpp
    src/io/xdmf.cpp
  # HDF5 is public: h5.hpp exposes hid_t so that the time step can add datasets of its own.
  PUBLIC_DEPS lbmix::lbm lbmix::ibm lbmix::particles fmt::fmt HDF5::HDF5
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
target_compile_definitions(lbmix_coupling PRIVATE
  LBMIX_VERSION="${PROJECT_VERSION}" LBMIX_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")
