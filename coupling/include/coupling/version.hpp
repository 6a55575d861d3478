#pragma once
// The code version recorded with every result (run.h5 attributes, summary.json). It comes from
// the CMake project version and the build, not from git, so that a tarball build reports it too.
#include <string>

namespace lbmix::coupling {

// "0.1.0": the project version of the top-level CMakeLists.txt.
const char* version();
// "lbmix 0.1.0 (Release, GCC 12.2.0)": version, build type and
// compiler, for the run.h5 attribute `code_version`.
std::string version_string();

} // namespace lbmix::coupling
