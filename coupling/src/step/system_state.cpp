#include "coupling/step/system_state.hpp"

#include "coupling/errors.hpp"

#include "ibm/sphere_surface.hpp"
#include "particles/neighbour_search.hpp"

#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace lbmix::coupling {

namespace {

particles::Box particle_box(const lbm::LatticeConfig& lc) {
  // Walls of the fluid grid are half-way planes at -1/2 and n - 1/2; a periodic axis has period n.
  particles::Box b;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = -0.5;
    b.hi[a] = lc.size[a] - 0.5;
    b.periodic[a] = lc.boundaries.periodic(a);
  }
  return b;
}

ibm::Vec3 v3(const Eigen::Vector3d& v) {
  return {v[0], v[1], v[2]};
}

// R(axis of w, |w| t) * R0: the orientation of a body spinning at constant w for a time t.
ibm::Mat3 spun(const Eigen::Vector3d& w, double t, const ibm::Mat3& r0) {
  const double rate = w.norm();
  if (!(rate > 0.0))
    return r0;
  const Eigen::Vector3d axis = w / rate;
  const ibm::Mat3 r = ibm::rotation_about_axis(v3(axis), rate * t);
  ibm::Mat3 out{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        out[3 * i + j] += r[3 * i + k] * r0[3 * k + j];
  return out;
}

void check_spheres(const SuspensionConfig& cfg, const particles::Box& box, std::vector<SphereInit>& init) {
  for (std::size_t i = 0; i < init.size(); ++i) {
    auto& s = init[i];
    if (s.input_radius <= 0.0)
      s.input_radius = s.radius;
    if (!(s.radius > 0.0) || !(s.density > 0.0) || !std::isfinite(s.radius) || !std::isfinite(s.density))
      throw InputError(
          fmt::format("spheres[{}]: radius = {} and density = {}; accepted: > 0", i, s.radius, s.density));
    for (int a = 0; a < 3; ++a) {
      if (box.periodic[a]) {
        if (2 * s.radius + 2 >= cfg.lattice.size[a])
          throw InputError(
              fmt::format("spheres[{}]: diameter {} does not fit the periodic length {} along {}", i,
                          2 * s.radius, cfg.lattice.size[a], "xyz"[a]));
        continue;
      }
      if (s.position[a] - s.radius < box.lo[a] || s.position[a] + s.radius > box.hi[a])
        throw InputError(
            fmt::format("spheres[{}] (centre {:.4g} {:.4g} {:.4g}, radius {:.4g}) overlaps the {} walls "
                        "at {} and {}; accepted centre range along {}: [{}, {}]",
                        i, s.position[0], s.position[1], s.position[2], s.radius, "xyz"[a], box.lo[a],
                        box.hi[a], "xyz"[a], box.lo[a] + s.radius, box.hi[a] - s.radius));
    }
  }
}

void check_overlaps(const particles::SphereSet& spheres, const particles::Box& box) {
  if (spheres.size() < 2)
    return;
  particles::NeighbourSearch ns;
  ns.build(spheres.position, spheres.radius, box, 0.0);
  for (const auto& p : ns.pairs()) {
    Eigen::Vector3d d = spheres.position[p.j] - spheres.position[p.i];
    for (int a = 0; a < 3; ++a)
      d[a] += p.image[a] * box.length(a);
    const double gap = d.norm() - spheres.radius[p.i] - spheres.radius[p.j];
    if (gap < 0.0)
      throw InputError(fmt::format("spheres[{}] and spheres[{}] overlap (surface gap {:.4g} lattice units); "
                                   "accepted: gap >= 0",
                                   p.i, p.j, gap));
  }
}

std::string gib(double bytes) {
  return fmt::format("{:.2f} GiB", bytes / (1024.0 * 1024.0 * 1024.0));
}

} // namespace

SupportShape sphere_support(const SystemState& s, std::size_t i, const std::array<double, 3>& centre) {
  SupportShape sh;
  sh.centre = centre;
  sh.ball_radius = s.spheres.radius[i] + 0.5 + 1e-9;
  sh.surface_radius = s.input_radius[i] + 1e-9;
  sh.reach = ibm::kernel_half_width(s.config.kernel) + 1e-9;
  return sh;
}

double sphere_support_bound(const SystemState& s, std::size_t i) {
  const double h = ibm::kernel_half_width(s.config.kernel);
  return std::max(s.spheres.radius[i] + 0.5, s.input_radius[i] + h * std::sqrt(3.0)) + 1e-9;
}

int motion_code(SphereMotion m) {
  return m == SphereMotion::Free ? 0 : m == SphereMotion::Fixed ? 1 : 2;
}

double estimate_memory_bytes(const SuspensionConfig& cfg, std::size_t spheres, std::size_t markers) {
  lbm::LatticeConfig lc = cfg.lattice;
  lc.with_force = true;
  const double cells = double(lc.size[0]) * double(lc.size[1]) * double(lc.size[2]);
  // Fluid (populations, force, velocity) + the IB mask (1 B/cell); per marker its 13 doubles, owner
  // and spread-plan entries (~130 B); per sphere its state and history (~40 doubles).
  return cells * (lbm::Lattice<double>::bytes_per_cell(lc) + 1.0) + double(markers) * 130.0 +
         double(spheres) * 400.0;
}

double available_memory_bytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:")
      return kb * 1024.0;
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

void check_memory(const SuspensionConfig& cfg, std::size_t n, std::size_t markers) {
  const double need = estimate_memory_bytes(cfg, n, markers), have = available_memory_bytes();
  if (have > 0 && need > 0.9 * have)
    throw InputError(fmt::format("the case needs about {} of memory ({} x {} x {} cells at {:.0f} B each, {} "
                                 "spheres, {} markers) but this machine has {} available; accepted: at most "
                                 "90 % of the available memory (reduce domain.size or the resolution)",
                                 gib(need), cfg.lattice.size[0], cfg.lattice.size[1], cfg.lattice.size[2],
                                 lbm::Lattice<double>::bytes_per_cell(cfg.lattice) + 1.0, n, markers,
                                 gib(have)));
}

void update_body_poses(SystemState& s, long long time) {
  const double t = double(time);
  for (std::size_t b = 0; b < s.body_info.size(); ++b) {
    const auto& info = s.body_info[b];
    switch (info.kinematics) {
    case BodyKinematics::Sphere: {
      const std::size_t i = info.sphere;
      s.bodies.set_state(b, v3(s.spheres.position[i]), ibm::identity_rotation(), v3(s.spheres.velocity[i]),
                         v3(s.spheres.angular_velocity[i]));
      break;
    }
    case BodyKinematics::Fixed:
      s.bodies.set_state(b, v3(info.centre0), info.orientation0, {0, 0, 0}, {0, 0, 0});
      break;
    case BodyKinematics::Driven:
    case BodyKinematics::Rotating: {
      // Poses from the time itself, not accumulated increments: the same bits after a restart.
      const Eigen::Vector3d c = info.centre0 + info.velocity * t;
      s.bodies.set_state(b, v3(c), spun(info.angular_velocity, t, info.orientation0), v3(info.velocity),
                         v3(info.angular_velocity));
      break;
    }
    }
  }
}

void update_velocity_field(SystemState& s) {
  auto& lat = *s.fluid;
  lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2));
}

SystemState make_state(const SuspensionConfig& cfg_in, const std::vector<SphereInit>& spheres_in,
                       std::vector<BodyInit> bodies_in) {
  SystemState s;
  s.config = cfg_in;
  auto& cfg = s.config;
  cfg.lattice.with_force = true;
  cfg.lattice.store_velocity = false; // the IB computes the velocity it needs from the populations
  try {
    lbm::validate(cfg.lattice);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (!(cfg.marker_spacing > 0.05 && cfg.marker_spacing <= 2.0))
    throw InputError(
        fmt::format("ibm.marker_spacing = {}; accepted: (0.05, 2] lattice spacings", cfg.marker_spacing));
  if (cfg.forcing_iterations < 1 || cfg.forcing_iterations > 50)
    throw InputError(fmt::format("ibm.iterations = {}; accepted: 1 to 50", cfg.forcing_iterations));
  s.box = particle_box(cfg.lattice);

  // Spheres: checked before anything big is allocated.
  std::vector<SphereInit> init = spheres_in;
  check_spheres(cfg, s.box, init);
  const std::size_t n = init.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto& si = init[i];
    s.spheres.add(s.box.wrap(si.position), si.radius, si.density, si.type, si.velocity, si.angular_velocity,
                  si.motion == SphereMotion::Free);
    s.motion.push_back(si.motion);
    s.input_radius.push_back(si.input_radius);
    s.sphere_id.push_back(si.id >= 0 ? si.id : std::int64_t(i));
  }
  check_overlaps(s.spheres, s.box);

  // Marker templates: one per distinct input radius, then the other bodies' own.
  std::map<double, std::int32_t> template_of_radius;
  std::size_t markers = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ag = s.input_radius[i];
    auto it = template_of_radius.find(ag);
    if (it == template_of_radius.end())
      it = template_of_radius.emplace(ag, s.bodies.add_template(ibm::sphere_markers(ag, cfg.marker_spacing)))
               .first;
    markers += s.bodies.templates[std::size_t(it->second)].size();
    s.sphere_body.push_back(s.bodies.add_body(it->second, v3(s.spheres.position[i])));
    IbBodyInfo info;
    info.name = "sphere";
    info.kinematics = BodyKinematics::Sphere;
    info.sphere = i;
    info.id = s.sphere_id[i];
    s.body_info.push_back(info);
  }
  for (auto& b : bodies_in) {
    if (b.kinematics == BodyKinematics::Sphere)
      throw std::invalid_argument("make_state: a BodyInit cannot have Sphere kinematics (give a SphereInit)");
    markers += b.markers.size();
    const auto tid = s.bodies.add_template(std::move(b.markers));
    const std::size_t idx = s.bodies.add_body(tid, v3(b.centre), {0, 0, 0}, {0, 0, 0}, b.orientation);
    IbBodyInfo info;
    info.name = b.name;
    info.kinematics = b.kinematics;
    info.id = b.id >= 0 ? b.id : std::int64_t(idx);
    info.centre0 = b.centre;
    info.orientation0 = b.orientation;
    if (b.kinematics == BodyKinematics::Driven)
      info.velocity = b.velocity;
    if (b.kinematics != BodyKinematics::Fixed)
      info.angular_velocity = b.angular_velocity;
    s.body_info.push_back(info);
    if (b.surface) {
      ContactBody cb;
      cb.body = idx;
      cb.surface = std::move(b.surface);
      s.contacts.push_back(std::move(cb));
    }
  }

  // Memory, before the big allocation (a 4096^3 box or a 25 GB settling column is refused here
  // rather than ending in std::bad_alloc).
  check_memory(cfg, n, markers);

  s.fluid = std::make_unique<lbm::Lattice<double>>(cfg.lattice);
  s.fluid->fill_force(cfg.body_force);
  s.fluid->initialise([](int, int, int) { return lbm::Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
  s.supports.mask.assign(s.fluid->cells(), 0);

  for (int a = 0; a < 3;
       ++a) { // zero loads until the first step computes them (observers read them at step 0)
    s.loads.force[a].assign(s.body_count(), 0.0);
    s.loads.torque[a].assign(s.body_count(), 0.0);
  }
  s.ib_force.assign(n, Eigen::Vector3d::Zero());
  s.ib_torque.assign(n, Eigen::Vector3d::Zero());
  s.lub_force.assign(n, Eigen::Vector3d::Zero());
  s.prev_velocity = s.spheres.velocity;
  s.prev_omega = s.spheres.angular_velocity;
  s.internal_p.assign(n, Eigen::Vector3d::Zero());
  s.internal_l.assign(n, Eigen::Vector3d::Zero());
  s.prev_internal_p = s.internal_p;
  s.prev_internal_l = s.internal_l;
  update_body_poses(s, 0);
  // Every body's markers at their set-up poses (observers see them at step 0); each step the forcing
  // poses the other bodies' here again and each sphere's into its thread's scratch set.
  ibm::pose_markers(s.bodies, s.markers);
  return s;
}

} // namespace lbmix::coupling
