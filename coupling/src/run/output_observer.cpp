#include "coupling/run/output_observer.hpp"

#include "coupling/io/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace lbmix::coupling {

namespace {

bool due(const StepPhase& p, long long interval) {
  return p.initial || p.last || (interval > 0 && p.step % interval == 0);
}

std::vector<double> interleave(const std::vector<Eigen::Vector3d>& v) {
  std::vector<double> out(3 * v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k)
      out[3 * i + std::size_t(k)] = v[i][k];
  return out;
}

} // namespace

OutputObserver::OutputObserver(RunOutput& out, OutputIntervals intervals) : out_(out), iv_(intervals) {}

ObserverAction OutputObserver::on_step(SystemState& s, const StepReport& r, const StepPhase& p) {
  if (!p.initial) {
    no_slip_max_ = std::max(no_slip_max_, r.no_slip.max);
    sphere_events_ += static_cast<long long>(r.events.sphere_events);
    wall_events_ += static_cast<long long>(r.events.wall_events);
  }
  const bool spheres = due(p, iv_.output_interval);
  const bool slice = iv_.slice_interval > 0 && due(p, iv_.slice_interval);
  const bool fields = iv_.field_interval > 0 && due(p, iv_.field_interval);
  const bool bodies = iv_.body_interval > 0 && due(p, iv_.body_interval) && s.body_count() > s.spheres.size();
  if (!(spheres || slice || fields || bodies) || p.step == last_written_)
    return ObserverAction::Continue;
  measure_fluid(s);
  if (spheres) {
    write_spheres(s);
    write_global(s, r);
    no_slip_max_ = 0;
    sphere_events_ = wall_events_ = 0;
  }
  if (bodies)
    write_bodies(s);
  if (slice)
    write_slice(s);
  if (fields)
    write_fields(s);
  out_.commit();
  last_written_ = p.step;
  return ObserverAction::Continue;
}

void OutputObserver::on_finish(SystemState&, const StepPhase&) {}

void OutputObserver::measure_fluid(SystemState& s) {
  auto& lat = *s.fluid;
  if (iv_.field_interval > 0 || iv_.slice_interval > 0) {
    rho_.resize(lat.cells());
    lat.compute_macroscopic(rho_.data(), lat.velocity(0), lat.velocity(1), lat.velocity(2));
  } else
    update_velocity_field(s);
  fluid_ke_ = lat.kinetic_energy();
  fluid_mass_ = lat.total_mass();
  const double *ux = lat.velocity(0), *uy = lat.velocity(1), *uz = lat.velocity(2);
  const std::ptrdiff_t cells = static_cast<std::ptrdiff_t>(lat.cells());
  double umax2 = 0.0;
#pragma omp parallel for reduction(max : umax2) schedule(static)
  for (std::ptrdiff_t i = 0; i < cells; ++i)
    umax2 = std::max(umax2, ux[i] * ux[i] + uy[i] * uy[i] + uz[i] * uz[i]);
  fluid_umax_ = std::sqrt(umax2);
}

void OutputObserver::write_spheres(const SystemState& s) {
  const auto& sp = s.spheres;
  const std::size_t n = sp.size();
  const long long step = s.step;
  const auto& units = out_.units();
  const auto series_n = std::min<std::size_t>(n, std::size_t(std::max<long long>(0, iv_.sphere_series_max)));
  std::string cols = "step";
  std::vector<Quantity> q{Quantity::time};
  if (units) {
    cols += ",t_s";
    q.push_back(Quantity::dimensionless); // already SI: its unit is in the column name
  }
  cols += ",x,y,z,ux,uy,uz,wx,wy,wz,fx,fy,fz,tx,ty,tz,flx,fly,flz";
  for (auto qq : {Quantity::length, Quantity::velocity, Quantity::frequency, Quantity::force,
                  Quantity::torque, Quantity::force})
    q.insert(q.end(), 3, qq);
  for (std::size_t i = 0; i < series_n; ++i) {
    std::vector<double> row{double(step)};
    if (units)
      row.push_back(units->time_si(double(step)));
    for (const auto* v : {&sp.position[i], &sp.velocity[i], &sp.angular_velocity[i], &s.ib_force[i],
                          &s.ib_torque[i], &s.lub_force[i]})
      row.insert(row.end(), {(*v)[0], (*v)[1], (*v)[2]});
    out_.append_series(fmt::format("sphere_{:06d}", s.sphere_id[i]), std::move(row), cols, q);
  }
  if (n == 0)
    return;
  std::vector<PointColumn> c;
  c.push_back({"radius", sp.radius, 1, Quantity::length, false, ""});
  std::vector<double> id(n), type(n), motion(n);
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = double(s.sphere_id[i]);
    type[i] = double(sp.type[i]);
    motion[i] = double(motion_code(s.motion[i]));
  }
  c.push_back({"id", std::move(id), 1, Quantity::dimensionless, true, ""});
  c.push_back({"type", std::move(type), 1, Quantity::dimensionless, true, "the case's sphere type tag"});
  c.push_back({"motion", std::move(motion), 1, Quantity::dimensionless, true, "0 free, 1 fixed, 2 driven"});
  c.push_back({"velocity", interleave(sp.velocity), 3, Quantity::velocity, false, ""});
  c.push_back({"angular_velocity", interleave(sp.angular_velocity), 3, Quantity::frequency, false, ""});
  c.push_back({"ib_force", interleave(s.ib_force), 3, Quantity::force, false, ""});
  c.push_back({"ib_torque", interleave(s.ib_torque), 3, Quantity::torque, false, ""});
  c.push_back({"lubrication_force", interleave(s.lub_force), 3, Quantity::force, false, ""});
  out_.write_points("spheres", step, interleave(sp.position), std::move(c));
}

void OutputObserver::write_global(const SystemState& s, const StepReport& r) {
  const auto& units = out_.units();
  std::vector<double> row{double(s.step)};
  std::string cols = "step";
  std::vector<Quantity> q{Quantity::time};
  if (units) {
    row.push_back(units->time_si(double(s.step)));
    cols += ",t_s";
    q.push_back(Quantity::dimensionless);
  }
  row.insert(row.end(),
             {particles::kinetic_energy(s.spheres), fluid_ke_, fluid_mass_, fluid_umax_, no_slip_max_,
              r.no_slip.rms, double(r.forcing_iterations), double(sphere_events_), double(wall_events_)});
  cols += ",sphere_kinetic_energy,fluid_kinetic_energy,fluid_mass,fluid_max_speed,no_slip_max,no_slip_rms,"
          "forcing_iterations,sphere_events,wall_events";
  q.insert(q.end(),
           {Quantity::energy, Quantity::energy, Quantity::mass, Quantity::velocity, Quantity::velocity,
            Quantity::velocity, Quantity::dimensionless, Quantity::dimensionless, Quantity::dimensionless});
  out_.append_series("global", std::move(row), cols, q);
}

void OutputObserver::write_bodies(const SystemState& s) {
  for (std::size_t b = s.spheres.size(); b < s.body_count(); ++b) {
    const std::size_t first = s.bodies.marker_begin[b], count = s.bodies.marker_count(b);
    std::vector<double> pos(3 * count), vel(3 * count), force(3 * count);
    for (std::size_t m = 0; m < count; ++m)
      for (int k = 0; k < 3; ++k) {
        pos[3 * m + std::size_t(k)] = s.markers.position[k][first + m];
        vel[3 * m + std::size_t(k)] = s.markers.u_target[k][first + m];
        force[3 * m + std::size_t(k)] = s.markers.force[k][first + m];
      }
    std::vector<PointColumn> c;
    c.push_back({"velocity", std::move(vel), 3, Quantity::velocity, false, ""});
    c.push_back({"force_density", std::move(force), 3, Quantity::force_density, false, ""});
    out_.write_points(s.body_info[b].name, s.step, std::move(pos), std::move(c));
  }
}

void OutputObserver::write_slice(const SystemState& s) {
  const auto& lat = *s.fluid;
  const auto n = lat.size();
  const std::array<std::size_t, 3> dims{std::size_t(n[0]), std::size_t(n[1]), std::size_t(n[2])};
  const int axis = iv_.slice_axis;
  const std::size_t index = std::size_t(iv_.slice_index);
  const std::size_t cells = lat.cells();
  std::vector<double> sl[4];
  for (int k = 0; k < 3; ++k)
    sl[k] = extract_slice<double>(std::span<const double>(lat.velocity(k), cells), dims, axis, index);
  sl[3] = extract_slice<double>(std::span<const double>(rho_), dims, axis, index);
  XdmfBlock block;
  block.dims = dims;
  block.dims[std::size_t(axis)] = 1;
  block.origin[std::size_t(axis)] = double(index);
  out_.write_field<double>(
      fmt::format("slice_{}", "xyz"[axis]), s.step, block,
      {{"velocity", {sl[0], sl[1], sl[2]}, Quantity::velocity}, {"density", {sl[3]}, Quantity::density}},
      false, Stored::float32);
}

void OutputObserver::write_fields(const SystemState& s) {
  const auto& lat = *s.fluid;
  const auto n = lat.size();
  const std::size_t cells = lat.cells();
  XdmfBlock block;
  block.dims = {std::size_t(n[0]), std::size_t(n[1]), std::size_t(n[2])};
  out_.write_field<double>(
      "fluid", s.step, block,
      {{"velocity",
        {std::span<const double>(lat.velocity(0), cells), std::span<const double>(lat.velocity(1), cells),
         std::span<const double>(lat.velocity(2), cells)},
        Quantity::velocity},
       {"density", {std::span<const double>(rho_)}, Quantity::density}},
      true, Stored::float32);
}

void OutputObserver::save(CheckpointWriter& w, const std::string& prefix) const {
  w.write<double>(
      prefix + "interval_stats",
      std::vector<double>{no_slip_max_, double(sphere_events_), double(wall_events_), double(last_written_)});
}

void OutputObserver::load(const CheckpointReader& r, const std::string& prefix) {
  const auto v = r.read<double>(prefix + "interval_stats");
  if (v.size() != 4)
    return;
  no_slip_max_ = v[0];
  sphere_events_ = static_cast<long long>(v[1]);
  wall_events_ = static_cast<long long>(v[2]);
  last_written_ = static_cast<long long>(v[3]);
}

} // namespace lbmix::coupling
