#include "ibm/rigid_bodies.hpp"

#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace lbmix::ibm {

Mat3 rotation_about_axis(const Vec3& axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  const double x = axis[0], y = axis[1], z = axis[2];
  return {t * x * x + c,     t * x * y - s * z, t * x * z + s * y, //
          t * x * y + s * z, t * y * y + c,     t * y * z - s * x, //
          t * x * z - s * y, t * y * z + s * x, t * z * z + c};
}

Mat3 rotation_from_quaternion(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z),       2.0 * (x * z + w * y), //
          2.0 * (x * y + w * z),       1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x), //
          2.0 * (x * z - w * y),       2.0 * (y * z + w * x),       1.0 - 2.0 * (x * x + y * y)};
}

void MarkerTemplate::add(const Vec3& x, double a) {
  for (int d = 0; d < 3; ++d)
    position[d].push_back(x[d]);
  area.push_back(a);
}

std::size_t RigidBodies::marker_count() const {
  return size() == 0 ? 0 : marker_begin.back() + marker_count(size() - 1);
}

std::int32_t RigidBodies::add_template(MarkerTemplate t) {
  templates.push_back(std::move(t));
  return static_cast<std::int32_t>(templates.size() - 1);
}

std::size_t RigidBodies::add_body(std::int32_t tid, const Vec3& c, const Vec3& v, const Vec3& w,
                                  const Mat3& r) {
  if (tid < 0 || static_cast<std::size_t>(tid) >= templates.size())
    throw std::out_of_range("ibm::RigidBodies::add_body: no template with this id");
  const std::size_t first = marker_count();
  template_id.push_back(tid);
  marker_begin.push_back(first);
  for (int d = 0; d < 3; ++d) {
    centre[d].push_back(c[d]);
    velocity[d].push_back(v[d]);
    omega[d].push_back(w[d]);
  }
  rotation.push_back(r);
  return size() - 1;
}

void RigidBodies::set_state(std::size_t b, const Vec3& c, const Mat3& r, const Vec3& v, const Vec3& w) {
  for (int d = 0; d < 3; ++d) {
    centre[d][b] = c[d];
    velocity[d][b] = v[d];
    omega[d][b] = w[d];
  }
  rotation[b] = r;
}

namespace {
void pose_body(const RigidBodies& bodies, MarkerSet& m, std::size_t b, std::size_t first) {
  const MarkerTemplate& t = bodies.templates[bodies.template_id[b]];
  const Mat3& R = bodies.rotation[b];
  const double cx = bodies.centre[0][b], cy = bodies.centre[1][b], cz = bodies.centre[2][b];
  const double vx = bodies.velocity[0][b], vy = bodies.velocity[1][b], vz = bodies.velocity[2][b];
  const double wx = bodies.omega[0][b], wy = bodies.omega[1][b], wz = bodies.omega[2][b];
  const std::size_t count = t.size();
  // The arrays as restrict pointers: the loop then runs as vectors of markers (the compiler had
  // to assume that the 11 output arrays might overlap the template's and kept it scalar).
  const double* __restrict tx = t.position[0].data();
  const double* __restrict ty = t.position[1].data();
  const double* __restrict tz = t.position[2].data();
  const double* __restrict ta = t.area.data();
  double* __restrict X = m.position[0].data() + first;
  double* __restrict Y = m.position[1].data() + first;
  double* __restrict Z = m.position[2].data() + first;
  double* __restrict U = m.u_target[0].data() + first;
  double* __restrict V = m.u_target[1].data() + first;
  double* __restrict W = m.u_target[2].data() + first;
  double* __restrict A = m.area.data() + first;
  std::int32_t* __restrict owner = m.body.data() + first;
  const double R0 = R[0], R1 = R[1], R2 = R[2], R3 = R[3], R4 = R[4], R5 = R[5], R6 = R[6], R7 = R[7],
               R8 = R[8];
  const auto id = static_cast<std::int32_t>(b);
#pragma omp simd
  for (std::size_t k = 0; k < count; ++k) {
    const double px = tx[k], py = ty[k], pz = tz[k];
    // r = R x_t is the lab-frame arm X - c.
    const double rx = R0 * px + R1 * py + R2 * pz;
    const double ry = R3 * px + R4 * py + R5 * pz;
    const double rz = R6 * px + R7 * py + R8 * pz;
    X[k] = cx + rx;
    Y[k] = cy + ry;
    Z[k] = cz + rz;
    U[k] = vx + (wy * rz - wz * ry);
    V[k] = vy + (wz * rx - wx * rz);
    W[k] = vz + (wx * ry - wy * rx);
    A[k] = ta[k];
    owner[k] = id;
  }
}
} // namespace

void pose_markers(const RigidBodies& bodies, MarkerSet& m) {
  const std::size_t total = bodies.marker_count();
  if (m.size() != total)
    m.resize(total);
  const auto nb = static_cast<std::ptrdiff_t>(bodies.size());
#pragma omp parallel for schedule(dynamic, 16) if (std::ptrdiff_t(m.size()) > parallel_min_markers)
  for (std::ptrdiff_t b = 0; b < nb; ++b)
    pose_body(bodies, m, std::size_t(b), bodies.marker_begin[std::size_t(b)]);
}

void pose_markers(const RigidBodies& bodies, MarkerSet& m, std::size_t first, std::size_t last) {
  if (m.size() != bodies.marker_count())
    throw std::invalid_argument("ibm::pose_markers: marker set not sized for these bodies");
  for (std::size_t b = first; b < last; ++b)
    pose_body(bodies, m, b, bodies.marker_begin[b]);
}

void pose_body_into(const RigidBodies& bodies, std::size_t b, MarkerSet& out) {
  const std::size_t count = bodies.marker_count(b);
  if (out.size() != count)
    out.resize(count);
  pose_body(bodies, out, b, 0);
}

void body_load(const RigidBodies& bodies, std::size_t b, const MarkerSet& m, std::size_t first,
               double spacing, BodyLoads& out) {
  const double cx = bodies.centre[0][b], cy = bodies.centre[1][b], cz = bodies.centre[2][b];
  const std::size_t last = first + bodies.marker_count(b);
  if (last > m.size())
    throw std::invalid_argument("ibm::body_load: the body's markers lie outside the marker set");
  double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
  for (std::size_t l = first; l < last; ++l) { // serial, in marker order: deterministic
    const double dv = m.area[l] * spacing;     // ΔV_l = A_l h
    const double gx = m.force[0][l] * dv, gy = m.force[1][l] * dv, gz = m.force[2][l] * dv;
    const double rx = m.position[0][l] - cx, ry = m.position[1][l] - cy, rz = m.position[2][l] - cz;
    fx += gx;
    fy += gy;
    fz += gz;
    tx += ry * gz - rz * gy;
    ty += rz * gx - rx * gz;
    tz += rx * gy - ry * gx;
  }
  // Action equals minus reaction: the markers push the fluid with Σ F ΔV.
  out.force[0][b] = -fx;
  out.force[1][b] = -fy;
  out.force[2][b] = -fz;
  out.torque[0][b] = -tx;
  out.torque[1][b] = -ty;
  out.torque[2][b] = -tz;
}

void body_loads(const RigidBodies& bodies, const MarkerSet& m, double spacing, BodyLoads& out) {
  const std::size_t n = bodies.size();
  for (int d = 0; d < 3; ++d) {
    out.force[d].assign(n, 0.0);
    out.torque[d].assign(n, 0.0);
  }
  body_loads(bodies, m, spacing, out, 0, n);
}

void body_loads(const RigidBodies& bodies, const MarkerSet& m, double spacing, BodyLoads& out,
                std::size_t first, std::size_t last) {
  const std::size_t n = bodies.size();
  if (last > n || first > last || out.force[0].size() != n)
    throw std::invalid_argument("ibm::body_loads: bodies out of range or loads not sized for these bodies");
  const auto b0 = static_cast<std::ptrdiff_t>(first), b1 = static_cast<std::ptrdiff_t>(last);
  const std::size_t markers = last > first ? bodies.marker_begin[last - 1] + bodies.marker_count(last - 1) -
                                                 bodies.marker_begin[first]
                                           : 0;
#pragma omp parallel for schedule(dynamic, 16) if (std::ptrdiff_t(markers) > parallel_min_markers)
  for (std::ptrdiff_t b = b0; b < b1; ++b)
    body_load(bodies, std::size_t(b), m, bodies.marker_begin[std::size_t(b)], spacing, out);
}

} // namespace lbmix::ibm
