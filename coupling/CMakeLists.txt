# libcoupling: units, configuration, output (HDF5/XDMF/JSON, checkpoints), progress and timers,
# validation references, and the time step that joins lbm, ibm and particles.
lbmix_add_library(coupling
  SOURCES
    src/checkpoint.cpp
    src/config.cpp
    src/errors.cpp
    src/flat_json.cpp
    src/h5.cpp
    src/output.cpp
    src/output_folder.cpp
    src/progress.cpp
    src/reference.cpp
    src/suspension.cpp
    src/calibration.cpp
    src/case_config.cpp
    src/run_output.cpp
    src/settling.cpp
    src/timers.cpp
    src/units.cpp
    src/version.cpp
    src/xdmf.cpp
  # HDF5 is public: h5.hpp exposes hid_t so that the time step can add datasets of its own.
  PUBLIC_DEPS lbmix::lbm lbmix::ibm lbmix::particles fmt::fmt HDF5::HDF5
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
target_compile_definitions(lbmix_coupling PRIVATE
  LBMIX_VERSION="${PROJECT_VERSION}" LBMIX_BUILD_TYPE="$<IF:$<CONFIG:>,unknown,$<CONFIG>>")
