#include "particles/hard_sphere_events.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lbmix::particles {

namespace {
constexpr std::uint8_t kPair = 0;
constexpr std::uint8_t kWall = 1;
constexpr std::uint8_t kExit = 2;
// The skin covers the largest displacement of two spheres over the step (2 v_max dt) with 10 %
// margin for velocities raised by collisions; larger excursions are caught by exit events.
constexpr double kSkinFactor = 2.2;
} // namespace

HardSphereEvents::HardSphereEvents(const Box& box, const EventConfig& cfg) : box_(box), cfg_(cfg) {
  for (int k = 0; k < 3; ++k)
    if (!(box.length(k) > 0.0))
      throw std::invalid_argument("HardSphereEvents: box length must be positive on axis " +
                                  std::to_string(k));
  if (!(cfg.model.restitution >= 0.0 && cfg.model.restitution <= 1.0))
    throw std::invalid_argument("HardSphereEvents: restitution must be in [0, 1]");
  if (!(cfg.model.friction >= 0.0))
    throw std::invalid_argument("HardSphereEvents: friction must be >= 0");
  if (!(cfg.skin_min_over_radius > 0.0 && cfg.skin_max_over_radius >= cfg.skin_min_over_radius))
    throw std::invalid_argument("HardSphereEvents: need 0 < skin_min_over_radius <= skin_max_over_radius");
}

void HardSphereEvents::push(const Event& e) {
  // (one entry per sphere plus stale ones; the vector keeps its capacity between steps)
  heap_.push_back(e);
  std::push_heap(heap_.begin(), heap_.end(), Later{});
}

void HardSphereEvents::bring_to(SphereSet& s, std::size_t i, double t) {
  s.position[i] += s.velocity[i] * (t - t_ref_[i]);
  t_ref_[i] = t;
}

double HardSphereEvents::pair_time(const SphereSet& s, std::uint32_t pid, double t) const {
  constexpr double never = std::numeric_limits<double>::infinity();
  const NeighbourPair& p = ns_.pairs()[pid];
  if (!s.mobile[p.i] && !s.mobile[p.j])
    return never;
  const Eigen::Vector3d r = position_at(s, p.j, t) + NeighbourSearch::shift(p, box_) - position_at(s, p.i, t);
  const Eigen::Vector3d w = s.velocity[p.j] - s.velocity[p.i];
  const double b = r.dot(w);
  if (!(b < 0.0))
    return never; // not approaching: straight lines never bring them closer
  const double sigma = s.radius[p.i] + s.radius[p.j];
  const double c = r.squaredNorm() - sigma * sigma;
  if (!(c > 0.0))
    return t; // approaching while in contact (round-off): collide now
  const double disc = b * b - w.squaredNorm() * c;
  if (!(disc > 0.0))
    return never; // they miss (or graze)
  const double te = t + c / (-b + std::sqrt(disc));
  return te <= dt_ ? te : never;
}

double HardSphereEvents::wall_time(const SphereSet& s, std::uint32_t i, double t, std::uint32_t& code) const {
  double best = std::numeric_limits<double>::infinity();
  if (!s.mobile[i])
    return best;
  const Eigen::Vector3d x = position_at(s, i, t);
  const double a = s.radius[i];
  for (int k = 0; k < 3; ++k) {
    if (box_.periodic[k])
      continue;
    const double v = s.velocity[i][k];
    double tau = 0.0;
    std::uint32_t c = 0;
    if (v < 0.0) {
      tau = std::max(0.0, x[k] - a - box_.lo[k]) / (-v);
      c = static_cast<std::uint32_t>(2 * k);
    } else if (v > 0.0) {
      tau = std::max(0.0, box_.hi[k] - a - x[k]) / v;
      c = static_cast<std::uint32_t>(2 * k + 1);
    } else {
      continue;
    }
    if (last_[i] == kWallBase + c)
      continue; // just reflected from this wall: moving away (or along it, for e = 0)
    const double te = t + tau;
    if (te <= dt_ && te < best) {
      best = te;
      code = c;
    }
  }
  return best;
}

double HardSphereEvents::exit_time(const SphereSet& s, std::uint32_t i, double t) const {
  constexpr double never = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d& v = s.velocity[i];
  const double vv = v.squaredNorm();
  if (!(vv > 0.0))
    return never;
  const Eigen::Vector3d d0 = position_at(s, i, t) - x_build_[i];
  const double h = 0.5 * skin_;
  const double b = d0.dot(v);
  const double c = d0.squaredNorm() - h * h;
  double tau = 0.0;
  if (c < 0.0)
    tau = (-b + std::sqrt(b * b - vv * c)) / vv; // the positive root: leaving the ball of radius h
  const double te = t + tau;
  return te < dt_ ? te : never;
}

bool HardSphereEvents::excluded(std::uint32_t pid) const {
  const NeighbourPair& p = ns_.pairs()[pid];
  return last_[p.i] == pid && last_[p.j] == pid;
}

void HardSphereEvents::predict_sphere(const SphereSet& s, std::uint32_t i, double t) {
  Event best{std::numeric_limits<double>::infinity(), i, 0, counter_[i], 0, kExit};
  for (std::uint32_t pid : ns_.pairs_of(i)) {
    if (excluded(pid))
      continue;
    const double te = pair_time(s, pid, t);
    if (te < best.t) {
      const NeighbourPair& p = ns_.pairs()[pid];
      best = Event{te, i, pid, counter_[i], counter_[p.i == i ? p.j : p.i], kPair};
    }
  }
  std::uint32_t code = 0;
  const double tw = wall_time(s, i, t, code);
  if (tw < best.t)
    best = Event{tw, i, code, counter_[i], 0, kWall};
  const double tx = exit_time(s, i, t);
  if (tx < best.t)
    best = Event{tx, i, 0, counter_[i], 0, kExit};
  if (best.t <= dt_)
    push(best);
}

void HardSphereEvents::rebuild(SphereSet& s, double t, bool first, StepStats& stats) {
  const std::size_t n = s.size();
  for (std::size_t i = 0; i < n; ++i) {
    bring_to(s, i, t);
    s.position[i] = box_.wrap(s.position[i]);
    x_build_[i] = s.position[i];
  }
  ns_.build(s.position, s.radius, box_, skin_);
  if (ns_.pairs().size() >= kWallBase)
    throw std::runtime_error("HardSphereEvents: too many neighbour pairs for 32-bit ids");
  heap_.clear();
  // Pair ids change: the just-collided exclusions are forgotten (at worst one extra event at t).
  std::fill(last_.begin(), last_.end(), kNone);
  if (first) {
    double worst = 0.0;
    for (const auto& p : ns_.pairs()) {
      const double d = (s.position[p.j] + NeighbourSearch::shift(p, box_) - s.position[p.i]).norm();
      const double gap = d - (s.radius[p.i] + s.radius[p.j]);
      worst = std::max(worst, -gap / std::min(s.radius[p.i], s.radius[p.j]));
    }
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        if (!box_.periodic[k] && s.mobile[i]) {
          const double a = s.radius[i];
          worst = std::max(worst, (box_.lo[k] - (s.position[i][k] - a)) / a);
          worst = std::max(worst, ((s.position[i][k] + a) - box_.hi[k]) / a);
        }
    stats.start_max_overlap_over_radius = worst;
  }
  // Earliest event per sphere, each pair evaluated once.
  best_t_.assign(n, std::numeric_limits<double>::infinity());
  best_code_.assign(n, 0);
  best_kind_.assign(n, kExit);
  const auto pairs = ns_.pairs();
  for (std::uint32_t pid = 0; pid < pairs.size(); ++pid) {
    const double te = pair_time(s, pid, t);
    if (te == std::numeric_limits<double>::infinity())
      continue;
    for (std::uint32_t k : {pairs[pid].i, pairs[pid].j})
      if (te < best_t_[k]) {
        best_t_[k] = te;
        best_code_[k] = pid;
        best_kind_[k] = kPair;
      }
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint32_t code = 0;
    const double tw = wall_time(s, i, t, code);
    if (tw < best_t_[i]) {
      best_t_[i] = tw;
      best_code_[i] = code;
      best_kind_[i] = kWall;
    }
    const double tx = exit_time(s, i, t);
    if (tx < best_t_[i]) {
      best_t_[i] = tx;
      best_kind_[i] = kExit;
    }
    if (best_t_[i] <= dt_) {
      std::uint32_t cb = 0;
      if (best_kind_[i] == kPair) {
        const NeighbourPair& p = pairs[best_code_[i]];
        cb = counter_[p.i == i ? p.j : p.i];
      }
      heap_.push_back({best_t_[i], i, best_code_[i], counter_[i], cb, best_kind_[i]});
    }
  }
  std::make_heap(heap_.begin(), heap_.end(), Later{});
}

StepStats HardSphereEvents::advance_with_collisions(SphereSet& s, double dt) {
  if (!(dt >= 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("HardSphereEvents::advance_with_collisions: dt must be finite and >= 0");
  StepStats stats;
  const std::size_t n = s.size();
  if (n == 0)
    return stats;
  if (n >= kNone)
    throw std::invalid_argument("HardSphereEvents: too many spheres for 32-bit ids");
  dt_ = dt;
  if (last_event_t_.size() != n)
    last_event_t_.assign(n, -std::numeric_limits<double>::infinity());
  t_ref_.assign(n, 0.0);
  counter_.resize(n, 0);
  last_.resize(n, kNone);
  x_build_.resize(n);

  double v_max = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    v_max = std::max(v_max, s.velocity[i].norm());
  const double a_max = s.max_radius();
  skin_ = std::clamp(kSkinFactor * v_max * dt, cfg_.skin_min_over_radius * a_max,
                     cfg_.skin_max_over_radius * a_max);
  stats.skin = skin_;

  rebuild(s, 0.0, true, stats);
  const double tc = cfg_.elastic_window_over_dt * dt;
  const std::size_t budget = cfg_.max_events_per_sphere * n + 1000;
  std::size_t events = 0;
  CollisionModel model = cfg_.model;

  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), Later{});
    const Event ev = heap_.back();
    heap_.pop_back();
    if (counter_[ev.a] != ev.ca)
      continue; // the owner changed since: it was re-predicted then
    const double t = ev.t;
    if (ev.kind == kExit) {
      rebuild(s, t, false, stats);
      ++stats.rebuilds;
      continue;
    }
    if (ev.kind == kWall) {
      const std::uint32_t i = ev.a;
      bring_to(s, i, t);
      const int axis = static_cast<int>(ev.b / 2);
      Eigen::Vector3d nrm = Eigen::Vector3d::Zero();
      nrm[axis] = (ev.b % 2 == 0) ? -1.0 : 1.0; // from the centre toward the wall
      const bool elastic = (t - last_event_t_[i] < tc);
      model.restitution = elastic ? 1.0 : cfg_.model.restitution;
      const ContactOutcome out =
          collide_with_wall(model, nrm, s.velocity[i], s.angular_velocity[i], s.radius[i]);
      ++counter_[i];
      last_[i] = kWallBase + ev.b;
      if (out != ContactOutcome::None) {
        last_event_t_[i] = t;
        ++stats.wall_events;
        stats.elastic_window_events += elastic && cfg_.model.restitution < 1.0;
        stats.sticking_events += out == ContactOutcome::Sticking;
      }
      predict_sphere(s, i, t);
    } else {
      const std::uint32_t pid = ev.b;
      const NeighbourPair& p = ns_.pairs()[pid];
      const std::uint32_t i = p.i;
      const std::uint32_t j = p.j;
      const std::uint32_t partner = (i == ev.a) ? j : i;
      if (counter_[partner] != ev.cb) {
        predict_sphere(s, ev.a, t); // the partner changed: find the owner's next event from now
        continue;
      }
      bring_to(s, i, t);
      bring_to(s, j, t);
      const Eigen::Vector3d r = s.position[j] + NeighbourSearch::shift(p, box_) - s.position[i];
      const double d = r.norm();
      ContactOutcome out = ContactOutcome::None;
      const bool elastic = (t - last_event_t_[i] < tc) || (t - last_event_t_[j] < tc);
      if (d > 0.0) { // coincident centres have no normal; cannot arise from a valid state
        model.restitution = elastic ? 1.0 : cfg_.model.restitution;
        out = collide(model, r / d,
                      ContactBody{s.velocity[i], s.angular_velocity[i], s.radius[i], s.inverse_mass(i)},
                      ContactBody{s.velocity[j], s.angular_velocity[j], s.radius[j], s.inverse_mass(j)});
      }
      ++counter_[i];
      ++counter_[j];
      last_[i] = pid;
      last_[j] = pid;
      if (out != ContactOutcome::None) {
        last_event_t_[i] = t;
        last_event_t_[j] = t;
        ++stats.sphere_events;
        stats.elastic_window_events += elastic && cfg_.model.restitution < 1.0;
        stats.sticking_events += out == ContactOutcome::Sticking;
      }
      predict_sphere(s, i, t);
      predict_sphere(s, j, t);
    }
    if (++events > budget)
      throw std::runtime_error("HardSphereEvents: more than " + std::to_string(budget) +
                               " events in one step (a collision cascade did not end)");
  }

  for (std::size_t i = 0; i < n; ++i) {
    bring_to(s, i, dt);
    s.position[i] = box_.wrap(s.position[i]);
    last_event_t_[i] -= dt;
  }
  return stats;
}

} // namespace lbmix::particles
