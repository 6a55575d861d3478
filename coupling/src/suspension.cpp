#include "coupling/suspension.hpp"

#include "coupling/errors.hpp"

#include "ibm/sphere_surface.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <map>
#include <stdexcept>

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

ibm::GridView<double> grid_view(lbm::Lattice<double>& lat) {
  ibm::GridView<double> g;
  g.n = lat.size();
  for (int a = 0; a < 3; ++a) {
    g.periodic[a] = lat.config().boundaries.periodic(a);
    g.u[a] = lat.velocity(a);
    g.force[a] = lat.force(a);
  }
  g.spacing = 1.0;
  return g;
}

// Index of the node (x, y, z) of an unwrapped support box, wrapped onto the lattice (boxes are
// clamped on walled axes, so only periodic axes ever wrap).
std::size_t wrapped_index(const lbm::Lattice<double>& lat, int x, int y, int z) {
  const auto n = lat.size();
  return lat.index((x % n[0] + n[0]) % n[0], (y % n[1] + n[1]) % n[1], (z % n[2] + n[2]) % n[2]);
}

} // namespace

Suspension::Suspension(const SuspensionConfig& cfg, const std::vector<SphereInit>& spheres)
    : cfg_(cfg), init_(spheres) {
  cfg_.lattice.with_force = true;
  cfg_.lattice.store_velocity = false; // the IB computes the velocity it needs from the populations
  try {
    lbm::validate(cfg_.lattice);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  if (!(cfg_.marker_spacing > 0.05 && cfg_.marker_spacing <= 2.0))
    throw InputError(
        fmt::format("ibm.marker_spacing = {}; accepted: (0.05, 2] lattice spacings", cfg_.marker_spacing));
  if (cfg_.forcing_iterations < 1 || cfg_.forcing_iterations > 50)
    throw InputError(fmt::format("ibm.iterations = {}; accepted: 1 to 50", cfg_.forcing_iterations));
  box_ = particle_box(cfg_.lattice);

  // Spheres: checked before anything big is allocated.
  for (std::size_t i = 0; i < init_.size(); ++i) {
    auto& s = init_[i];
    if (s.input_radius <= 0.0)
      s.input_radius = s.radius;
    if (!(s.radius > 0.0) || !(s.density > 0.0) || !std::isfinite(s.radius) || !std::isfinite(s.density))
      throw InputError(
          fmt::format("spheres[{}]: radius = {} and density = {}; accepted: > 0", i, s.radius, s.density));
    for (int a = 0; a < 3; ++a) {
      if (box_.periodic[a]) {
        if (2 * s.radius + 2 >= cfg_.lattice.size[a])
          throw InputError(
              fmt::format("spheres[{}]: diameter {} does not fit the periodic length {} along {}", i,
                          2 * s.radius, cfg_.lattice.size[a], "xyz"[a]));
        continue;
      }
      if (s.position[a] - s.radius < box_.lo[a] || s.position[a] + s.radius > box_.hi[a])
        throw InputError(
            fmt::format("spheres[{}] (centre {:.4g} {:.4g} {:.4g}, radius {:.4g}) overlaps the {} walls "
                        "at {} and {}; accepted centre range along {}: [{}, {}]",
                        i, s.position[0], s.position[1], s.position[2], s.radius, "xyz"[a], box_.lo[a],
                        box_.hi[a], "xyz"[a], box_.lo[a] + s.radius, box_.hi[a] - s.radius));
    }
    spheres_.add(box_.wrap(s.position), s.radius, s.density, s.type, s.velocity, s.angular_velocity,
                 s.motion == SphereMotion::Free);
  }
  if (spheres_.size() > 1) {
    particles::NeighbourSearch ns;
    ns.build(spheres_.position, spheres_.radius, box_, 0.0);
    for (const auto& p : ns.pairs()) {
      Eigen::Vector3d d = spheres_.position[p.j] - spheres_.position[p.i];
      for (int a = 0; a < 3; ++a)
        d[a] += p.image[a] * box_.length(a);
      const double gap = d.norm() - spheres_.radius[p.i] - spheres_.radius[p.j];
      if (gap < 0.0)
        throw InputError(
            fmt::format("spheres[{}] and spheres[{}] overlap (surface gap {:.4g} lattice units); "
                        "accepted: gap >= 0",
                        p.i, p.j, gap));
    }
  }

  lattice_ = std::make_unique<lbm::Lattice<double>>(cfg_.lattice);
  lattice_->fill_force(cfg_.body_force);
  lattice_->initialise([](int, int, int) { return lbm::Macroscopic<double>{1.0, {0.0, 0.0, 0.0}}; });
  mask_.assign(lattice_->cells(), 0);

  particles::EventConfig ec;
  ec.model = cfg_.collision;
  events_ = std::make_unique<particles::HardSphereEvents>(box_, ec);
  // Lubrication: every contact implicit (particles/implicit_lubrication.hpp). a0 of s0 and s1 is the
  // reference radius, or the smallest sphere radius (the paper's base radius a0) when it is 0.
  particles::NearContactParams np;
  np.model = cfg_.lubrication_model;
  np.viscosity = fluid_viscosity(); // mu = rho nu with rho_f = 1
  np.s0_over_a = cfg_.lubrication_s0_over_a;
  np.s1_over_a = cfg_.lubrication_s1_over_a;
  np.reference_radius =
      cfg_.lubrication_reference_radius > 0.0 ? cfg_.lubrication_reference_radius : spheres_.min_radius();
  np.delta0 = cfg_.lubrication_exact.delta0;
  np.delta1 = cfg_.lubrication_exact.delta1;
  np.eps_wall0 = cfg_.lubrication_exact.eps_wall0;
  np.eps_wall1 = cfg_.lubrication_exact.eps_wall1;
  np.eps_pair0 = cfg_.lubrication_exact.eps_pair0;
  np.eps_pair1 = cfg_.lubrication_exact.eps_pair1;
  np.grid_spacing = 1.0;                              // dx
  np.diffusion_length = std::sqrt(fluid_viscosity()); // sqrt(nu dt), dt = 1
  try {
    lubrication_ = std::make_unique<particles::ImplicitLubrication>(np);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }

  // One marker template per distinct input radius.
  std::map<double, std::int32_t> template_of_radius;
  for (std::size_t i = 0; i < init_.size(); ++i) {
    const double ag = init_[i].input_radius;
    auto it = template_of_radius.find(ag);
    if (it == template_of_radius.end())
      it = template_of_radius.emplace(ag, bodies_.add_template(ibm::sphere_markers(ag, cfg_.marker_spacing)))
               .first;
    const auto& x = spheres_.position[i];
    const auto& v = spheres_.velocity[i];
    const auto& w = spheres_.angular_velocity[i];
    bodies_.add_body(it->second, {x[0], x[1], x[2]}, {v[0], v[1], v[2]}, {w[0], w[1], w[2]});
  }
  const std::size_t n = spheres_.size();
  ib_force_.assign(n, Eigen::Vector3d::Zero());
  ib_torque_.assign(n, Eigen::Vector3d::Zero());
  lub_force_.assign(n, Eigen::Vector3d::Zero());
  internal_dp_.assign(n, Eigen::Vector3d::Zero());
  internal_dl_.assign(n, Eigen::Vector3d::Zero());
  previous_.reset(spheres_);
  internal_p_.assign(n, Eigen::Vector3d::Zero());
  internal_l_.assign(n, Eigen::Vector3d::Zero());
  prev_internal_p_ = internal_p_;
  prev_internal_l_ = internal_l_;

  t_fluid_ = timers_.add("fluid");
  t_ibm_ = timers_.add("ibm");
  t_particles_ = timers_.add("particles");
}

const StepReport& Suspension::step() {
  {
    auto s = timers_.scope(t_fluid_);
    fluid_substep();
  }
  {
    auto s = timers_.scope(t_ibm_);
    ibm_substep();
  }
  {
    auto s = timers_.scope(t_particles_);
    particles_substep();
  }
  ++time_;
  return report_;
}

void Suspension::fluid_substep() {
  lattice_->step();
}

void Suspension::mark_supports() {
  // Undo last step's marks: the IB force lived only inside them (spreading never leaves a
  // sphere's support box), so resetting them to the body force clears it.
  const auto n = lattice_->size();
  auto for_box = [&](const std::array<int, 6>& b, auto&& fn) {
    for (int z = b[4]; z <= b[5]; ++z)
      for (int y = b[2]; y <= b[3]; ++y)
        for (int x = b[0]; x <= b[1]; ++x)
          fn(wrapped_index(*lattice_, x, y, z));
  };
  for (const auto& b : marked_)
    for_box(b, [&](std::size_t idx) {
      mask_[idx] = 0;
      for (int a = 0; a < 3; ++a)
        lattice_->force(a)[idx] = cfg_.body_force[a];
    });
  marked_.clear();
  const double reach = ibm::kernel_half_width(cfg_.kernel) + 1.0;
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    std::array<int, 6> b{};
    for (int a = 0; a < 3; ++a) {
      const double c = spheres_.position[i][a], r = init_[i].input_radius + reach;
      int lo = int(std::floor(c - r)), hi = int(std::ceil(c + r));
      if (!box_.periodic[a]) {
        lo = std::max(lo, 0);
        hi = std::min(hi, n[a] - 1);
      } else if (hi - lo + 1 > n[a]) {
        lo = 0;
        hi = n[a] - 1;
      }
      b[2 * a] = lo;
      b[2 * a + 1] = hi;
    }
    for_box(b, [&](std::size_t idx) { mask_[idx] = 1; });
    marked_.push_back(b);
  }
}

void Suspension::ibm_substep() {
  if (spheres_.size() == 0)
    return;
  mark_supports();
  auto& lat = *lattice_;
  // The IB drives the velocity at the END of the coming collision (its post-collision momentum, which
  // holds the whole force: Guo) to the surface velocity, so u* counts the body force in full and
  // the response of that velocity to an added force density is 1/rho. Driving the velocity of the
  // collision itself (half the force, response 1/(2 rho)) leaves a neutral period-two mode: the
  // half force carried into the next step is corrected back by the next forcing, and with exact
  // multi-direct forcing the IB force then alternates in sign (seen as a growing oscillation of
  // freely moving spheres).
  lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2), mask_.data(), 1.0);
  for (std::size_t i = 0; i < spheres_.size(); ++i) {
    const auto& x = spheres_.position[i];
    const auto& v = spheres_.velocity[i];
    const auto& w = spheres_.angular_velocity[i];
    bodies_.set_state(i, {x[0], x[1], x[2]}, ibm::identity_rotation(), {v[0], v[1], v[2]},
                      {w[0], w[1], w[2]});
  }
  ibm::pose_markers(bodies_, markers_);
  plan_.build(lat.size(), grid_view(lat).periodic, 1.0, cfg_.kernel, markers_);
  ibm::ForcingConfig fc;
  fc.response = 1.0; // rho_f = 1, see above
  fc.max_iterations = cfg_.forcing_iterations;
  fc.tolerance = cfg_.forcing_tolerance;
  fc.measure_final_error = true;
  const auto rep = ibm::direct_forcing(grid_view(lat), plan_, markers_, fc);
  report_.no_slip = rep.final_error;
  report_.forcing_iterations = rep.iterations;
  ibm::body_loads(bodies_, markers_, 1.0, loads_);
  if (cfg_.integrator == ParticleIntegrator::InternalMomentum)
    measure_internal_momentum();
  for (std::size_t i = 0; i < spheres_.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      ib_force_[i][a] = loads_.force[a][i];
      ib_torque_[i][a] = loads_.torque[a][i];
    }
}

void Suspension::measure_internal_momentum() {
  // Velocity after the forcing sweeps (the one the next collision sees) in each sphere's support
  // box, weighted by phi = clamp(a + 1/2 - |x - c|, 0, 1), a linear volume fraction across the
  // surface whose integral is the sphere volume to O(dx^2). Parallel over spheres, each summed in
  // a fixed order: independent of the thread count.
  const auto& lat = *lattice_;
  prev_internal_p_.swap(internal_p_);
  prev_internal_l_.swap(internal_l_);
  const std::ptrdiff_t count = std::ptrdiff_t(spheres_.size());
#pragma omp parallel for schedule(dynamic) if (count > 16)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const auto& b = marked_[std::size_t(i)];
    const Eigen::Vector3d c = spheres_.position[std::size_t(i)];
    const double a = spheres_.radius[std::size_t(i)];
    Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
    for (int z = b[4]; z <= b[5]; ++z)
      for (int y = b[2]; y <= b[3]; ++y)
        for (int x = b[0]; x <= b[1]; ++x) {
          const Eigen::Vector3d r(x - c[0], y - c[1], z - c[2]);
          const double phi = std::clamp(a + 0.5 - r.norm(), 0.0, 1.0);
          if (phi == 0.0)
            continue;
          const std::size_t idx = wrapped_index(lat, x, y, z);
          const Eigen::Vector3d u(lat.velocity(0)[idx], lat.velocity(1)[idx], lat.velocity(2)[idx]);
          P += phi * u;
          L += phi * r.cross(u);
        }
    internal_p_[std::size_t(i)] = P;
    internal_l_[std::size_t(i)] = L;
  }
  if (!have_internal_) { // first step: no earlier value, no correction
    prev_internal_p_ = internal_p_;
    prev_internal_l_ = internal_l_;
    have_internal_ = true;
  }
}

void Suspension::particles_substep() {
  const std::size_t n = spheres_.size();
  if (n == 0)
    return;
  const double dt = 1.0, rho_f = 1.0;
  // Velocity update of the free spheres (particles/velocity_update.hpp) with the IB force and torque;
  // fixed and driven spheres keep their prescribed velocity.
  if (cfg_.integrator == ParticleIntegrator::InternalMomentum) {
    for (std::size_t i = 0; i < n; ++i) {
      internal_dp_[i] = internal_p_[i] - prev_internal_p_[i];
      internal_dl_[i] = internal_l_[i] - prev_internal_l_[i];
    }
    particles::internal_momentum_update(spheres_, dt, rho_f, cfg_.gravity, ib_force_, ib_torque_,
                                        internal_dp_, internal_dl_, previous_);
  } else if (cfg_.integrator == ParticleIntegrator::SplitDerivative) {
    particles::split_derivative_update(spheres_, dt, rho_f, cfg_.gravity, ib_force_, ib_torque_, previous_);
  } else {
    particles::rigid_internal_fluid_update(spheres_, dt, rho_f, cfg_.gravity, ib_force_, ib_torque_,
                                           previous_);
  }
  // Lubrication, backward Euler after the update (the velocity the spheres are about to move with).
  std::fill(lub_force_.begin(), lub_force_.end(), Eigen::Vector3d::Zero());
  if (cfg_.lubrication)
    lubrication_->apply(spheres_, box_, dt, lub_force_);
  for (std::size_t i = 0; i < n; ++i)
    if (!spheres_.velocity[i].allFinite() || !spheres_.angular_velocity[i].allFinite())
      throw NumericalError(
          fmt::format("sphere {} has a non-finite velocity at step {} (instability)", i, time_));
  report_.events = events_->advance_with_collisions(spheres_, dt);
}

void Suspension::update_velocity_field() {
  auto& lat = *lattice_;
  lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2));
}

} // namespace lbmix::coupling
