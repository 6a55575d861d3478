#pragma once
// Contact of spheres with a moving rigid body (the impeller), the paper's rule ("Modeling
// Approach"): each step every sphere is checked for overlap with the body; an overlapping sphere
// that approaches the surface has its normal relative velocity reversed,
//   u_r = (u_p - u_b)·n < 0,   u_p~ = u_p - 2 u_r n,
// with n the outward unit normal of the body surface and u_b the body's velocity at the contact
// (Omega × r for the impeller). Only the linear velocity changes (the rule has no tangential
// part). No lubrication acts on the body (paper).
//
// The reversal is repeated at every step in which an overlapping sphere approaches again: a rule
// that reverses only at the first detection lets the fluid, other spheres or the next blade
// passage push a sphere that is still overlapping deeper in (the demo tank at 30 revolutions:
// 24 % of a sphere's volume inside a blade). A separating sphere is left alone (reversing it would
// drive it into the body). The per-sphere state (overlapping or not) counts first detections
// (new contacts) and is checkpointed.
#include "particles/sphere_set.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace lbmix::particles {

// What the body's callback returns for a sphere centre x: the signed distance from x to the body
// surface (positive outside the body), the outward unit normal at the nearest surface point and
// the body velocity there.
struct BodySurfacePoint {
  double distance = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
};

struct BodyContactStats {
  std::size_t new_contacts = 0;         // first detections this call
  std::size_t reversals = 0;            // velocity reversals carried out this call
  std::size_t in_contact = 0;           // spheres overlapping the body after this call
  double max_overlap_over_radius = 0.0; // largest (a - distance)/a among overlapping spheres
};

class BodyContact {
public:
  // Checks every mobile sphere against the body. `query(const Eigen::Vector3d& centre)` returns a
  // BodySurfacePoint; a sphere overlaps if distance < radius. Writes velocity of spheres in new
  // contact and the per-sphere contact state. If the set's size changed the state is reset.
  template <class Query>
  BodyContactStats apply(SphereSet& s, Query&& query) {
    if (state_.size() != s.size())
      state_.assign(s.size(), 0);
    BodyContactStats st;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (!s.mobile[i]) {
        state_[i] = 0;
        continue;
      }
      const BodySurfacePoint b = query(static_cast<const Eigen::Vector3d&>(s.position[i]));
      const double a = s.radius[i];
      if (!(b.distance < a)) {
        state_[i] = 0;
        continue;
      }
      ++st.in_contact;
      st.max_overlap_over_radius = std::max(st.max_overlap_over_radius, (a - b.distance) / a);
      if (!state_[i]) {
        state_[i] = 1;
        ++st.new_contacts;
      }
      const double ur = (s.velocity[i] - b.velocity).dot(b.normal);
      if (ur < 0.0) {
        s.velocity[i] -= 2.0 * ur * b.normal;
        ++st.reversals;
      }
    }
    return st;
  }

  // Per-sphere contact state (1 = overlapping since an earlier call), for checkpoints.
  const std::vector<std::uint8_t>& state() const { return state_; }
  void set_state(std::vector<std::uint8_t> st) { state_ = std::move(st); }

private:
  std::vector<std::uint8_t> state_;
};

} // namespace lbmix::particles
