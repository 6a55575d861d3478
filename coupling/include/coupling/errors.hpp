#pragma once
// The error types behind the exit codes of design.md ("Interfaces the checks rely on"):
// 0 success, 2 bad input, 3 numerical failure. Library code throws; only the apps map to codes.
#include <stdexcept>
#include <string>

namespace lbmix::coupling {

// Bad input: an unknown key, a value of the wrong type or out of range, an inconsistent set of
// parameters (e.g. tau <= 0.5), a missing file, an output folder that would be overwritten.
// The message names the key (or file) and, where there is one, the accepted range. Exit code 2.
class InputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// A numerical failure during a run (NaN, instability, overlap blow-up). Exit code 3.
class NumericalError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Writing the results failed (disk full, file size limit, permissions): what was written before
// stays readable and the run can resume from its last checkpoint. Exit code 1.
class OutputError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Exit code for an exception escaping a subcommand: 2 for InputError, 3 for NumericalError,
// 1 for anything else (a bug or an I/O failure that is not the user's input).
int exit_code_for(const std::exception& e) noexcept;

} // namespace lbmix::coupling
