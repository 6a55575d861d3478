#include "coupling/step/stages.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"

#include "ibm/transfer.hpp"
#include "particles/lubrication.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <numbers>

namespace lbmix::coupling {

namespace {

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

double sphere_volume(double a) {
  return 4.0 / 3.0 * std::numbers::pi * a * a * a;
}

// Index of the node (x, y, z) of an unwrapped support box, wrapped onto the lattice (boxes are
// clamped on walled axes, so only periodic axes ever wrap).
std::size_t wrapped_index(const lbm::Lattice<double>& lat, int x, int y, int z) {
  const auto n = lat.size();
  return lat.index((x % n[0] + n[0]) % n[0], (y % n[1] + n[1]) % n[1], (z % n[2] + n[2]) % n[2]);
}

template <class Fn>
void for_box(const lbm::Lattice<double>& lat, const std::array<int, 6>& b, Fn&& fn) {
  for (int z = b[4]; z <= b[5]; ++z)
    for (int y = b[2]; y <= b[3]; ++y)
      for (int x = b[0]; x <= b[1]; ++x)
        fn(wrapped_index(lat, x, y, z));
}

// ---------------------------------------------------------------------------------------------
class FluidStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override { s.fluid->step(); }

private:
  StageInfo info_{"fluid", "fluid", "populations, force density",
                  "populations (one collide-and-stream, Guo forcing, half-way bounce-back walls)"};
};

// ---------------------------------------------------------------------------------------------
class IbForcingStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport& rep) override {
    if (s.body_count() == 0)
      return;
    ibm::pose_markers(s.bodies, s.markers);
    mark_supports(s);
    auto& lat = *s.fluid;
    // u* = (sum c f + F)/rho at the support cells: the velocity after the coming collision (stages.hpp).
    lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2),
                            s.supports.mask.data(), 1.0);
    const auto g = grid_view(lat);
    plan_.build(lat.size(), g.periodic, 1.0, s.config.kernel, s.markers);
    ibm::ForcingConfig fc;
    fc.response = 1.0; // rho_f = 1, see stages.hpp
    fc.max_iterations = s.config.forcing_iterations;
    fc.tolerance = s.config.forcing_tolerance;
    fc.measure_final_error = true;
    const auto r = ibm::direct_forcing(g, plan_, s.markers, fc);
    rep.no_slip = r.final_error;
    rep.forcing_iterations = r.iterations;
  }

private:
  // Undo last step's marks: the IB force lived only inside them (spreading never leaves a body's
  // support), so resetting them to the body force clears it. Then mark this step's supports.
  void mark_supports(SystemState& s) {
    auto& lat = *s.fluid;
    auto& sup = s.supports;
    const auto& bf = s.config.body_force;
    auto reset = [&](std::size_t idx) {
      sup.mask[idx] = 0;
      for (int a = 0; a < 3; ++a)
        lat.force(a)[idx] = bf[a];
    };
    for (const auto& b : sup.sphere_box)
      for_box(lat, b, reset);
    for (const auto idx : sup.body_cells)
      reset(idx);
    sup.sphere_box.clear();
    sup.body_cells.clear();

    const auto n = lat.size();
    const double reach = ibm::kernel_half_width(s.config.kernel) + 1.0;
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
      std::array<int, 6> b{};
      for (int a = 0; a < 3; ++a) {
        const double c = s.spheres.position[i][a], r = s.input_radius[i] + reach;
        int lo = int(std::floor(c - r)), hi = int(std::ceil(c + r));
        if (!s.box.periodic[a]) {
          lo = std::max(lo, 0);
          hi = std::min(hi, n[a] - 1);
        } else if (hi - lo + 1 > n[a]) {
          lo = 0;
          hi = n[a] - 1;
        }
        b[2 * a] = lo;
        b[2 * a + 1] = hi;
      }
      for_box(lat, b, [&](std::size_t idx) { sup.mask[idx] = 1; });
      sup.sphere_box.push_back(b);
    }
    // Other bodies (the impeller): the stencil cells of their posed markers, with the stencils the
    // transfer itself uses (so that no cell the forcing reads or writes is left unmarked).
    const std::size_t first_other = s.spheres.size();
    if (first_other == s.body_count())
      return;
    const int w = ibm::kernel_width(s.config.kernel);
    const std::array<bool, 3> periodic{s.box.periodic[0], s.box.periodic[1], s.box.periodic[2]};
    const std::size_t m_end = s.markers.size();
    for (std::size_t m = s.bodies.marker_begin[first_other]; m < m_end; ++m) {
      ibm::AxisStencil st[3];
      for (int a = 0; a < 3; ++a)
        st[a] = ibm::make_axis_stencil(s.config.kernel, s.markers.position[a][m], n[a], periodic[a]);
      for (int k = 0; k < w; ++k)
        for (int j = 0; j < w; ++j)
          for (int i = 0; i < w; ++i) {
            const std::size_t idx = lat.index(st[0].node[i], st[1].node[j], st[2].node[k]);
            if (!sup.mask[idx]) {
              sup.mask[idx] = 1;
              sup.body_cells.push_back(idx);
            }
          }
    }
  }

  ibm::SpreadPlan plan_;
  StageInfo info_{"ib_forcing", "ibm", "populations, body poses and velocities, last step's supports",
                  "force density (body force + IB force in the supports), velocity in the supports, marker "
                  "forces, supports"};
};

// ---------------------------------------------------------------------------------------------
class BodyLoadsStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport&) override {
    if (s.body_count() == 0)
      return;
    ibm::body_loads(s.bodies, s.markers, 1.0, s.loads);
    if (s.config.integrator == ParticleIntegrator::InternalMomentum)
      measure_internal_momentum(s);
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
      const std::size_t b = s.sphere_body[i];
      for (int a = 0; a < 3; ++a) {
        s.ib_force[i][a] = s.loads.force[a][b];
        s.ib_torque[i][a] = s.loads.torque[a][b];
      }
    }
  }

private:
  // Velocity after the forcing sweeps (the one the next collision sees) in each sphere's support
  // box, weighted by phi = clamp(a + 1/2 - |x - c|, 0, 1), a linear volume fraction across the
  // surface whose integral is the sphere volume to O(dx^2). Parallel over spheres, each summed in
  // a fixed order: independent of the thread count. Distances use the minimum image on periodic
  // axes: a support box that spans a whole periodic axis was clamped to [0, n) (mark_supports), so
  // its nodes are not all on the sphere's side of the box.
  static void measure_internal_momentum(SystemState& s) {
    const auto& lat = *s.fluid;
    const auto n = lat.size();
    s.prev_internal_p.swap(s.internal_p);
    s.prev_internal_l.swap(s.internal_l);
    const std::ptrdiff_t count = std::ptrdiff_t(s.spheres.size());
#pragma omp parallel for schedule(dynamic) if (count > 16)
    for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
      const std::size_t i = std::size_t(ii);
      const auto& b = s.supports.sphere_box[i];
      const Eigen::Vector3d c = s.spheres.position[i];
      const double a = s.spheres.radius[i];
      Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
      for (int z = b[4]; z <= b[5]; ++z)
        for (int y = b[2]; y <= b[3]; ++y)
          for (int x = b[0]; x <= b[1]; ++x) {
            Eigen::Vector3d r(x - c[0], y - c[1], z - c[2]);
            for (int k = 0; k < 3; ++k)
              if (s.box.periodic[k] && std::abs(r[k]) > 0.5 * n[k])
                r[k] -= n[k] * std::round(r[k] / n[k]);
            const double phi = std::clamp(a + 0.5 - r.norm(), 0.0, 1.0);
            if (phi == 0.0)
              continue;
            const std::size_t idx = wrapped_index(lat, x, y, z);
            const Eigen::Vector3d u(lat.velocity(0)[idx], lat.velocity(1)[idx], lat.velocity(2)[idx]);
            P += phi * u;
            L += phi * r.cross(u);
          }
      s.internal_p[i] = P;
      s.internal_l[i] = L;
    }
    if (!s.have_internal) { // first step: no earlier value, no correction
      s.prev_internal_p = s.internal_p;
      s.prev_internal_l = s.internal_l;
      s.have_internal = true;
    }
  }

  StageInfo info_{"body_loads", "ibm", "marker forces and positions, velocity in the supports, body poses",
                  "force and torque per body and per sphere, internal-fluid momentum P, L of the spheres"};
};

// ---------------------------------------------------------------------------------------------
class ParticleStage final : public Stage {
public:
  explicit ParticleStage(const SystemState& s) {
    particles::EventConfig ec;
    ec.model = s.config.collision;
    events_ = std::make_unique<particles::HardSphereEvents>(s.box, ec);
    particles::LubricationParams lp;
    lp.viscosity = s.viscosity(); // mu = rho nu with rho_f = 1
    lp.s0_over_a = s.config.lubrication_s0_over_a;
    lp.s1_over_a = s.config.lubrication_s1_over_a;
    lp.reference_radius = s.config.lubrication_reference_radius;
    lp.walls = false; // sphere-wall lubrication is integrated implicitly below
    lubrication_ = std::make_unique<particles::LubricationForces>(lp);
  }
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport& rep) override {
    const std::size_t n = s.spheres.size();
    if (n == 0)
      return;
    const auto& cfg = s.config;
    if (cfg.lubrication)
      lubrication_->compute(s.spheres, s.box, s.lub_force);
    const double dt = 1.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (s.motion[i] != SphereMotion::Free)
        continue; // fixed and driven spheres keep their prescribed velocity
      const double a = s.spheres.radius[i], rho_p = s.spheres.density[i];
      const double mp = rho_p * sphere_volume(a), mf = sphere_volume(a); // rho_f = 1
      const Eigen::Vector3d force = s.ib_force[i] + s.lub_force[i] + (mp - mf) * cfg.gravity;
      const double ip = 0.4 * mp * a * a;
      Eigen::Vector3d& u = s.spheres.velocity[i];
      Eigen::Vector3d& w = s.spheres.angular_velocity[i];
      const Eigen::Vector3d du_old = u - s.prev_velocity[i], dw_old = w - s.prev_omega[i];
      s.prev_velocity[i] = u;
      s.prev_omega[i] = w;
      if (cfg.integrator == ParticleIntegrator::InternalMomentum) {
        u += (dt * force + (s.internal_p[i] - s.prev_internal_p[i])) / mp;
        w += (dt * s.ib_torque[i] + (s.internal_l[i] - s.prev_internal_l[i])) / ip;
      } else if (cfg.integrator == ParticleIntegrator::SplitDerivative) {
        u += dt * force / mp + (mf / mp) * du_old;
        w += dt * s.ib_torque[i] / ip + (1.0 / rho_p) * dw_old;
      } else {
        // (m_p - m_f) dU/dt = F: unstable as rho_p -> rho_f; kept to show why the split is used.
        u += dt * force / (mp - mf);
        w += dt * s.ib_torque[i] / (ip * (1.0 - 1.0 / rho_p));
      }
      if (cfg.lubrication)
        s.lub_force[i] += implicit_wall_lubrication(s, i, mp, dt);
      if (!u.allFinite() || !w.allFinite())
        throw NumericalError(fmt::format("sphere {} has a non-finite velocity at step {} (instability)",
                                         s.sphere_id[i], s.step));
    }
    rep.events = events_->advance_with_collisions(s.spheres, dt);
    rep.contact = {};
    for (auto& cb : s.contacts) {
      const auto st = cb.contact.apply(
          s.spheres, [&](const Eigen::Vector3d& x) { return cb.surface(s.bodies, cb.body, x); });
      rep.contact.new_contacts += st.new_contacts;
      rep.contact.reversals += st.reversals;
      rep.contact.in_contact += st.in_contact;
      rep.contact.max_overlap_over_radius =
          std::max(rep.contact.max_overlap_over_radius, st.max_overlap_over_radius);
    }
  }

  void save(CheckpointWriter& w, const std::string& prefix) const override {
    w.write<double>(prefix + "last_event_times", events_->last_event_times());
  }
  void load(const CheckpointReader& r, const std::string& prefix) override {
    events_->set_last_event_times(r.read<double>(prefix + "last_event_times"));
  }

private:
  // Sphere-wall lubrication (paper Eq. 4 in the a_i -> infinity limit): F = -c (u.n) n with
  // c = 6 pi mu a^2 (1/max(s, s1) - 1/s0) for a gap s <= s0, n the unit normal toward the wall.
  // Near saturation c dt/m_p is large (about 9 for a = 4 cells at ten Cate's E4 viscosity), where
  // an explicit update reverses and amplifies the approach velocity: integrate it implicitly,
  // u.n <- (u.n)/(1 + c dt/m_p), which only ever slows the normal motion. Returns the force.
  static Eigen::Vector3d implicit_wall_lubrication(SystemState& s, std::size_t i, double mp, double dt) {
    const auto& cfg = s.config;
    const double a = s.spheres.radius[i];
    const double a_ref = cfg.lubrication_reference_radius > 0 ? cfg.lubrication_reference_radius : a;
    const double s0 = cfg.lubrication_s0_over_a * a_ref, s1 = cfg.lubrication_s1_over_a * a_ref;
    const double mu = s.viscosity(); // rho_f = 1
    Eigen::Vector3d& u = s.spheres.velocity[i];
    Eigen::Vector3d force = Eigen::Vector3d::Zero();
    for (int ax = 0; ax < 3; ++ax) {
      if (s.box.periodic[ax])
        continue;
      for (int side = 0; side < 2; ++side) {
        const double gap = side == 0 ? s.spheres.position[i][ax] - a - s.box.lo[ax]
                                     : s.box.hi[ax] - s.spheres.position[i][ax] - a;
        if (gap > s0)
          continue;
        const double c = particles::lubrication_magnitude(mu, std::numeric_limits<double>::infinity(), a, gap,
                                                          1.0, s0, s1);
        const double sign = side == 0 ? -1.0 : 1.0; // component of u toward this wall: sign * u[ax]
        const double un = sign * u[ax];
        const double un_new = un / (1.0 + std::abs(c) * dt / mp);
        force[ax] += sign * mp * (un_new - un) / dt;
        u[ax] = sign * un_new;
      }
    }
    return force;
  }

  std::unique_ptr<particles::HardSphereEvents> events_;
  std::unique_ptr<particles::LubricationForces> lubrication_;
  StageInfo info_{"particles", "particles",
                  "sphere state, IB loads, internal momenta, gravity, contact bodies' poses",
                  "sphere velocities and positions (velocity update, implicit wall lubrication, hard-sphere "
                  "events, body contacts), previous velocities, lubrication force, contact states"};
};

// ---------------------------------------------------------------------------------------------
class BodyKinematicsStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override { update_body_poses(s, s.step + 1); }

private:
  StageInfo info_{"body_kinematics", "ibm", "sphere state, prescribed body motions, time",
                  "body poses and velocities at the end of the step"};
};

} // namespace

std::unique_ptr<Stage> make_fluid_stage() {
  return std::make_unique<FluidStage>();
}
std::unique_ptr<Stage> make_ib_forcing_stage() {
  return std::make_unique<IbForcingStage>();
}
std::unique_ptr<Stage> make_body_loads_stage() {
  return std::make_unique<BodyLoadsStage>();
}
std::unique_ptr<Stage> make_particle_stage(const SystemState& state) {
  return std::make_unique<ParticleStage>(state);
}
std::unique_ptr<Stage> make_body_kinematics_stage() {
  return std::make_unique<BodyKinematicsStage>();
}

TimeStep make_coupled_step(const SystemState& state) {
  TimeStep t;
  t.add(make_fluid_stage());
  t.add(make_ib_forcing_stage());
  t.add(make_body_loads_stage());
  t.add(make_particle_stage(state));
  t.add(make_body_kinematics_stage());
  return t;
}

} // namespace lbmix::coupling
