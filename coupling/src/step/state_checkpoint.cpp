#include "coupling/step/state_checkpoint.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"

#include "lbm/d3q19.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <span>

namespace lbmix::coupling {

namespace {

std::vector<double> flatten(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      out[3 * i + std::size_t(k)] = v[i][k];
  return out;
}

void unflatten(const CheckpointReader& r, const std::string& name, std::vector<Eigen::Vector3d>& v) {
  const auto flat = r.read<double>(name);
  if (flat.size() != 3 * v.size())
    throw InputError(fmt::format("checkpoint array '{}' has {} values; this case needs {}", name, flat.size(),
                                 3 * v.size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      v[i][k] = flat[3 * i + std::size_t(k)];
}

template <class T>
void read_exact(const CheckpointReader& r, const std::string& name, std::vector<T>& v) {
  auto got = r.read<T>(name);
  if (got.size() != v.size())
    throw InputError(
        fmt::format("checkpoint array '{}' has {} values; this case needs {}", name, got.size(), v.size()));
  v = std::move(got);
}

} // namespace

void save_state(CheckpointWriter& w, const SystemState& s) {
  const auto& lat = *s.fluid;
  const std::size_t cells = lat.cells();
  w.write_scalar("step", static_cast<long long>(s.step));
  w.write_scalar("lattice_time", static_cast<long long>(lat.time()));
  w.write_scalar("cells", static_cast<long long>(cells));
  for (int q = 0; q < lbm::d3q19::Q; ++q)
    w.write<double>(fmt::format("fluid/f{:02d}", q), std::span<const double>(lat.storage(q), cells));
  for (int a = 0; a < 3; ++a)
    w.write<double>(fmt::format("fluid/force_{}", "xyz"[a]), std::span<const double>(lat.force(a), cells));

  const auto& sp = s.spheres;
  w.write_scalar("spheres", static_cast<long long>(sp.size()));
  w.write<double>("spheres/position", flatten(sp.position));
  w.write<double>("spheres/velocity", flatten(sp.velocity));
  w.write<double>("spheres/angular_velocity", flatten(sp.angular_velocity));
  w.write<double>("spheres/radius", sp.radius);
  w.write<double>("spheres/density", sp.density);
  std::vector<std::int32_t> type(sp.type.begin(), sp.type.end()), motion;
  for (auto m : s.motion)
    motion.push_back(motion_code(m));
  w.write<std::int32_t>("spheres/type", type);
  w.write<std::uint8_t>("spheres/mobile", sp.mobile);
  w.write<std::int32_t>("spheres/motion", motion);
  w.write<double>("spheres/input_radius", s.input_radius);
  w.write<std::int64_t>("spheres/id", s.sphere_id);
  w.write<double>("spheres/prev_velocity", flatten(s.prev_velocity));
  w.write<double>("spheres/prev_omega", flatten(s.prev_omega));
  w.write<double>("spheres/internal_p", flatten(s.internal_p));
  w.write<double>("spheres/internal_l", flatten(s.internal_l));
  w.write<double>("spheres/prev_internal_p", flatten(s.prev_internal_p));
  w.write<double>("spheres/prev_internal_l", flatten(s.prev_internal_l));
  w.write_scalar("have_internal", static_cast<long long>(s.have_internal ? 1 : 0));
  w.write<double>("spheres/ib_force", flatten(s.ib_force));
  w.write<double>("spheres/ib_torque", flatten(s.ib_torque));
  w.write<double>("spheres/lub_force", flatten(s.lub_force));

  w.write_scalar("bodies", static_cast<long long>(s.body_count()));
  for (int a = 0; a < 3; ++a) {
    w.write<double>(fmt::format("bodies/force_{}", "xyz"[a]), s.loads.force[a]);
    w.write<double>(fmt::format("bodies/torque_{}", "xyz"[a]), s.loads.torque[a]);
  }
  std::vector<std::int32_t> boxes;
  for (const auto& b : s.supports.sphere_box)
    boxes.insert(boxes.end(), b.begin(), b.end());
  w.write<std::int32_t>("supports/sphere_box", boxes);
  std::vector<double> balls;
  for (const auto& b : s.supports.sphere_ball)
    balls.insert(balls.end(), b.begin(), b.end());
  w.write<double>("supports/sphere_ball", balls);
  // Sorted: their order in memory depends on the thread count (plan_supports), the set does not.
  std::vector<std::uint64_t> cells_marked(s.supports.body_cells.begin(), s.supports.body_cells.end());
  std::sort(cells_marked.begin(), cells_marked.end());
  w.write<std::uint64_t>("supports/body_cells", cells_marked);
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    w.write<std::uint8_t>(fmt::format("contacts/{}", c), s.contacts[c].contact.state());
}

void load_state(const CheckpointReader& r, SystemState& s) {
  auto& lat = *s.fluid;
  const std::size_t cells = lat.cells();
  if (r.scalar_int("cells") != static_cast<long long>(cells))
    throw InputError(
        fmt::format("the checkpoint holds {} fluid cells; this case has {}", r.scalar_int("cells"), cells));
  if (r.scalar_int("spheres") != static_cast<long long>(s.spheres.size()) ||
      r.scalar_int("bodies") != static_cast<long long>(s.body_count()))
    throw InputError(fmt::format("the checkpoint holds {} spheres and {} bodies; this case has {} and {}",
                                 r.scalar_int("spheres"), r.scalar_int("bodies"), s.spheres.size(),
                                 s.body_count()));
  for (int q = 0; q < lbm::d3q19::Q; ++q)
    r.read<double>(fmt::format("fluid/f{:02d}", q), std::span<double>(lat.storage(q), cells));
  for (int a = 0; a < 3; ++a)
    r.read<double>(fmt::format("fluid/force_{}", "xyz"[a]), std::span<double>(lat.force(a), cells));
  lat.set_time(r.scalar_int("lattice_time"));
  s.step = r.scalar_int("step");

  auto& sp = s.spheres;
  unflatten(r, "spheres/position", sp.position);
  unflatten(r, "spheres/velocity", sp.velocity);
  unflatten(r, "spheres/angular_velocity", sp.angular_velocity);
  read_exact(r, "spheres/radius", sp.radius);
  read_exact(r, "spheres/density", sp.density);
  std::vector<std::int32_t> type(sp.size()), motion(sp.size());
  read_exact(r, "spheres/type", type);
  sp.type.assign(type.begin(), type.end());
  read_exact(r, "spheres/mobile", sp.mobile);
  read_exact(r, "spheres/motion", motion);
  for (std::size_t i = 0; i < motion.size(); ++i)
    s.motion[i] = motion[i] == 0   ? SphereMotion::Free
                  : motion[i] == 1 ? SphereMotion::Fixed
                                   : SphereMotion::Driven;
  read_exact(r, "spheres/input_radius", s.input_radius);
  read_exact(r, "spheres/id", s.sphere_id);
  unflatten(r, "spheres/prev_velocity", s.prev_velocity);
  unflatten(r, "spheres/prev_omega", s.prev_omega);
  unflatten(r, "spheres/internal_p", s.internal_p);
  unflatten(r, "spheres/internal_l", s.internal_l);
  unflatten(r, "spheres/prev_internal_p", s.prev_internal_p);
  unflatten(r, "spheres/prev_internal_l", s.prev_internal_l);
  s.have_internal = r.scalar_int("have_internal") != 0;
  unflatten(r, "spheres/ib_force", s.ib_force);
  unflatten(r, "spheres/ib_torque", s.ib_torque);
  unflatten(r, "spheres/lub_force", s.lub_force);

  for (int a = 0; a < 3; ++a) {
    s.loads.force[a] = r.read<double>(fmt::format("bodies/force_{}", "xyz"[a]));
    s.loads.torque[a] = r.read<double>(fmt::format("bodies/torque_{}", "xyz"[a]));
  }
  const auto boxes = r.read<std::int32_t>("supports/sphere_box");
  const auto balls = r.read<double>("supports/sphere_ball");
  if (boxes.size() % 6 != 0 || balls.size() % 4 != 0 || boxes.size() / 6 != balls.size() / 4)
    throw InputError("checkpoint arrays 'supports/sphere_box' and 'supports/sphere_ball' are not one box and "
                     "one ball per sphere");
  if (!boxes.empty() && boxes.size() / 6 != s.spheres.size()) // (none: no forcing planned yet)
    throw InputError(
        fmt::format("checkpoint array 'supports/sphere_box' holds {} boxes; this case has {} spheres",
                    boxes.size() / 6, s.spheres.size()));
  auto& sup = s.supports;
  sup.planned_step = -1; // the coming forcing's supports are planned again
  sup.next_marked = false;
  sup.force_reset = false;
  sup.sphere_box.clear();
  sup.sphere_ball.clear();
  sup.runs.clear();
  sup.run_begin.assign(1, 0);
  std::fill(sup.mask.begin(), sup.mask.end(), 0);
  const auto n = lat.size();
  const std::array<bool, 3> periodic{s.box.periodic[0], s.box.periodic[1], s.box.periodic[2]};
  for (std::size_t k = 0; k < boxes.size() / 6; ++k) {
    const std::array<int, 6> b{boxes[6 * k],     boxes[6 * k + 1], boxes[6 * k + 2],
                               boxes[6 * k + 3], boxes[6 * k + 4], boxes[6 * k + 5]};
    const std::array<double, 4> ball{balls[4 * k], balls[4 * k + 1], balls[4 * k + 2], balls[4 * k + 3]};
    sup.sphere_box.push_back(b);
    sup.sphere_ball.push_back(ball);
    support_runs(n, periodic, b, sphere_support(s, k, {ball[0], ball[1], ball[2]}), sup.runs);
    sup.run_begin.push_back(sup.runs.size());
  }
  for (const auto& run : sup.runs) {
    if (run.cell + run.count > cells)
      throw InputError("checkpoint array 'supports/sphere_box' names cells outside the lattice");
    std::fill_n(sup.mask.begin() + std::ptrdiff_t(run.cell), run.count, std::uint8_t(1));
  }
  const auto marked = r.read<std::uint64_t>("supports/body_cells");
  s.supports.body_cells.assign(marked.begin(), marked.end());
  for (const auto idx : s.supports.body_cells) {
    if (idx >= cells)
      throw InputError("checkpoint array 'supports/body_cells' names a cell outside the lattice");
    s.supports.mask[idx] = 1;
  }
  for (std::size_t c = 0; c < s.contacts.size(); ++c)
    s.contacts[c].contact.set_state(r.read<std::uint8_t>(fmt::format("contacts/{}", c)));
  update_body_poses(s, s.step);
  ibm::pose_markers(s.bodies, s.markers);
}

} // namespace lbmix::coupling
