#include "ibm/markers.hpp"

namespace lbmix::ibm {

void MarkerSet::resize(std::size_t count) {
  for (int d = 0; d < 3; ++d) {
    position[d].resize(count, 0.0);
    u_target[d].resize(count, 0.0);
    u_interp[d].resize(count, 0.0);
    force[d].resize(count, 0.0);
  }
  area.resize(count, 0.0);
  body.resize(count, -1);
}

std::size_t MarkerSet::add(const Vec3& x, double a, const Vec3& u, std::int32_t owner) {
  const std::size_t l = size();
  resize(l + 1);
  for (int d = 0; d < 3; ++d) {
    position[d][l] = x[d];
    u_target[d][l] = u[d];
  }
  area[l] = a;
  body[l] = owner;
  return l;
}

} // namespace lbmix::ibm
