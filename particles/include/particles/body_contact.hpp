#pragma once
// Contact of spheres with a moving rigid body (the impeller), the paper's soft-sphere-like rule
// ("Modeling Approach"): each step every sphere is checked for overlap with the body; at the FIRST
// detection of overlap the normal relative velocity is reversed,
//   u_r = (u_p - u_b)·n,   u_p~ = u_p - 2 u_r n,
// with n the outward unit normal of the body surface and u_b the body's velocity at the contact
// (Omega × r for the impeller). The contact state is kept per sphere, so the reversal is not
// repeated while the overlap persists; it is cleared when the overlap ends. Only the linear
// velocity changes (the rule has no tangential part). No lubrication acts on the body (paper).
//
// The reversal is applied only if the sphere is approaching the surface (u_r < 0) at first
// detection: reversing a separating velocity would drive the sphere into the body, which is not
// what the rule is for (the overlap can only have been caused by approach, but the body may have
// swept over a sphere that already moves away from it). Such a contact is still marked.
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
  std::size_t reversals = 0;            // of those, velocity reversals carried out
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
      if (state_[i])
        continue;
      state_[i] = 1;
      ++st.new_contacts;
      const double ur = (s.velocity[i] - b.velocity).dot(b.normal);
      if (ur < 0.0) {
        s.velocity[i] -= 2.0 * ur * b.normal;
        ++st.reversals;
      }
    }
    return st;
  }

  // Per-sphere contact state (1 = overlapping and already reversed), for checkpoints.
  const std::vector<std::uint8_t>& state() const { return state_; }
  void set_state(std::vector<std::uint8_t> st) { state_ = std::move(st); }

private:
  std::vector<std::uint8_t> state_;
};

} // namespace lbmix::particles
