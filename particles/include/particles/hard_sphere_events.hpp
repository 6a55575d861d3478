#pragma once
// Event-driven hard-sphere motion within one time step, as in the paper ("Modeling Approach"):
// all spheres move ballistically; the earliest sphere-sphere or sphere-wall contact is found,
// every sphere is frozen there, the event is carried out with the two-parameter model
// (collision_model.hpp) and motion continues until the next event or the end of the step.
//
// How (Rapaport-style event-driven dynamics, restricted to [0, dt]):
// - Predictions: exact contact times, the smaller root of |r + w tau| = a_i + a_j for approaching
//   pairs (r·w < 0, written in the cancellation-free form tau = c/(-b + sqrt(b^2 - |w|^2 c))), and
//   the linear flight time to a wall plane for walls. An approaching pair already in contact
//   (round-off) collides at once (tau = 0).
// - Only pairs closer than a skin are predicted (cell-list neighbour search at the start of the
//   step); skin = clamp(2.2 v_max dt, skin_min, skin_max) * (radii as configured). Each sphere also
//   gets an "exit" event when it has moved skin/2 since the list was built; it triggers a rebuild
//   at that instant, so a pair not in the list can never touch (both moved < skin/2).
// - Each sphere keeps one event in a binary heap: its earliest predicted one (pair, wall or exit),
//   ordered by (time, kind, sphere, partner), a total order, so the outcome does not depend on push
//   order. A collision counter per sphere marks stale events: an event whose owner has changed is
//   dropped (the owner was re-predicted then); one whose partner has changed makes the owner be
//   re-predicted at that instant (its other candidates cannot be earlier: neither side changed).
//   This keeps the heap near N entries (Rapaport, The Art of Molecular Dynamics Simulation, ch. 14).
//   Spheres are frozen lazily: each keeps the time of its last update, and positions at time t are
//   x + v (t - t_ref); this is the same as advancing everyone to every event, but O(1) per event.
// - A pair that has just collided is not re-predicted against each other until one of them takes
//   part in another event: after the event they separate (or, for e = 0, stay in contact without
//   approaching) along straight lines, and round-off in G·n must not make them collide again at
//   zero time. The same holds for a sphere and the wall it just hit.
// - Dense beds (resting contacts, inelastic collapse): with e < 1 a column of touching spheres on a
//   floor gives infinitely many collisions in zero time (each round reduces the velocities by a
//   factor). We use the TC model of Luding & McNamara (1998, Granular Matter 1:113): a collision of
//   a sphere whose previous event was less than tc = elastic_window_over_dt * dt ago is elastic
//   (e = 1, friction unchanged). Elastic hard-sphere cascades end after finitely many events, so the
//   step terminates; the energy lost is the same as with e except in those (nearly) simultaneous
//   cascades. With the paper's e = 1 the window changes nothing. As a last guard a step throws
//   std::runtime_error after max_events_per_sphere * N events.
// Post-conditions of a step: positions at t = dt, wrapped into the box on periodic axes; no two
// spheres overlap and no sphere crosses a wall beyond round-off (if none did at the start).
// The velocity update (external forces) is a separate step: equations_of_motion.hpp.
#include "particles/box.hpp"
#include "particles/collision_model.hpp"
#include "particles/neighbour_search.hpp"
#include "particles/sphere_set.hpp"

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace lbmix::particles {

struct EventConfig {
  CollisionModel model{};
  // TC-model window tc/dt (a contact duration; 0 switches it off). For the paper's glass spheres
  // real contact times are microseconds and dt is ~30 us, so tc ~ 0.01 dt is physical; a much
  // smaller window lets near-collapse cascades of e < 1 beds run to ~100 events per sphere per step.
  double elastic_window_over_dt = 0.01;
  double skin_min_over_radius = 0.02; // skin bounds, in units of the largest radius
  double skin_max_over_radius = 1.0;
  std::size_t max_events_per_sphere = 10000; // per step, then throw (a resting bed takes ~10)
};

struct StepStats {
  std::size_t sphere_events = 0;         // sphere-sphere collisions carried out
  std::size_t wall_events = 0;           // sphere-wall collisions carried out
  std::size_t elastic_window_events = 0; // of those, made elastic by the TC window
  std::size_t sticking_events = 0;
  std::size_t rebuilds = 0; // neighbour-list rebuilds inside the step (after the first)
  double skin = 0.0;
  // Largest overlap at the start of the step (over listed pairs and walls), over the smaller radius.
  double start_max_overlap_over_radius = 0.0;
};

class HardSphereEvents {
public:
  HardSphereEvents(const Box& box, const EventConfig& cfg);

  // Moves all spheres over dt, carrying out every collision in it. Throws std::runtime_error if the
  // event budget of a step is exhausted. Pre: dt >= 0 and finite.
  StepStats advance_with_collisions(SphereSet& s, double dt);

  const Box& box() const { return box_; }
  const EventConfig& config() const { return cfg_; }
  void set_model(const CollisionModel& m) { cfg_.model = m; }

  // The only state carried from one step to the next: per sphere the time of its last event,
  // relative to the start of the next step (the TC window, -infinity if none). For checkpoints;
  // set_last_event_times() before the first step of a resumed run.
  const std::vector<double>& last_event_times() const { return last_event_t_; }
  void set_last_event_times(std::vector<double> t) { last_event_t_ = std::move(t); }

private:
  struct Event {
    double t;
    std::uint32_t a;  // owner sphere
    std::uint32_t b;  // pair id, wall code (2 axis + side) or unused
    std::uint32_t ca; // counters of owner and partner at prediction
    std::uint32_t cb;
    std::uint8_t kind; // 0 pair, 1 wall, 2 exit
  };
  struct Later {
    bool operator()(const Event& x, const Event& y) const {
      if (x.t != y.t)
        return x.t > y.t;
      if (x.kind != y.kind)
        return x.kind > y.kind;
      if (x.a != y.a)
        return x.a > y.a;
      return x.b > y.b;
    }
  };
  static constexpr std::uint32_t kNone = 0xffffffffu;
  static constexpr std::uint32_t kWallBase = 0xfffffff0u;

  void rebuild(SphereSet& s, double t, bool first, StepStats& stats);
  void bring_to(SphereSet& s, std::size_t i, double t);
  Eigen::Vector3d position_at(const SphereSet& s, std::size_t i, double t) const {
    return s.position[i] + s.velocity[i] * (t - t_ref_[i]);
  }
  void push(const Event& e);
  // Contact time (absolute, in [t, dt]) of pair pid, or +infinity.
  double pair_time(const SphereSet& s, std::uint32_t pid, double t) const;
  // Earliest wall contact of sphere i (writes the wall code), or +infinity.
  double wall_time(const SphereSet& s, std::uint32_t i, double t, std::uint32_t& code) const;
  double exit_time(const SphereSet& s, std::uint32_t i, double t) const;
  bool excluded(std::uint32_t pid) const;
  // Pushes the earliest event of sphere i from time t (nothing if none before dt).
  void predict_sphere(const SphereSet& s, std::uint32_t i, double t);

  Box box_;
  EventConfig cfg_;
  double dt_ = 0.0;
  double skin_ = 0.0;
  NeighbourSearch ns_;
  std::vector<Event> heap_;
  std::vector<double> t_ref_;
  std::vector<double> last_event_t_; // relative to the current step's start
  std::vector<std::uint32_t> counter_;
  std::vector<std::uint32_t> last_; // last event of each sphere: pair id or kWallBase + wall code
  std::vector<double> best_t_;      // scratch of the initial prediction
  std::vector<std::uint32_t> best_code_;
  std::vector<std::uint8_t> best_kind_;
  std::vector<Eigen::Vector3d> x_build_;
};

} // namespace lbmix::particles
