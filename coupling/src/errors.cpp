#include "coupling/errors.hpp"

namespace lbmix::coupling {

int exit_code_for(const std::exception& e) noexcept {
  if (dynamic_cast<const InputError*>(&e) != nullptr)
    return 2;
  if (dynamic_cast<const NumericalError*>(&e) != nullptr)
    return 3;
  return 1;
}

} // namespace lbmix::coupling
