#pragma once
// Rigid bodies carrying marker sets: spheres, and later the impeller (a marker template with given
// body-frame positions and area weights).
//
// Each body has a centre c, orientation R (body frame → lab frame), velocity V and angular velocity
// Ω (lab frame), and a marker template (body-frame positions x_t relative to c, area weights).
// Posing (pose_markers) writes, for each marker, X = c + R x_t and the rigid surface velocity
// U = V + Ω × (X - c) (the paper, "Numerical procedure": the surface velocity has contributions
// from the translational and rotational motion). The markers of body b occupy the contiguous index
// range [marker_begin[b], marker_begin[b] + template size) of the MarkerSet.
#include "ibm/grid_view.hpp"
#include "ibm/markers.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lbmix::ibm {

using Mat3 = std::array<double, 9>; // row-major 3×3

inline constexpr Mat3 identity_rotation() {
  return {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
}
// Rotation by `angle` (radians) about the unit vector `axis` (Rodrigues' formula).
Mat3 rotation_about_axis(const Vec3& axis, double angle);
// Rotation matrix of a unit quaternion (w, x, y, z).
Mat3 rotation_from_quaternion(const std::array<double, 4>& q);

// A body-frame marker set: positions relative to the body centre and area weights.
struct MarkerTemplate {
  std::array<std::vector<double>, 3> position;
  std::vector<double> area;
  std::size_t size() const { return area.size(); }
  void add(const Vec3& x, double a);
};

// Bodies, one array per property.
struct RigidBodies {
  std::vector<MarkerTemplate> templates;
  std::vector<std::int32_t> template_id;
  std::vector<std::size_t> marker_begin; // first marker of each body in the MarkerSet
  std::array<std::vector<double>, 3> centre;
  std::array<std::vector<double>, 3> velocity;
  std::array<std::vector<double>, 3> omega;
  std::vector<Mat3> rotation;

  std::size_t size() const { return template_id.size(); }
  std::size_t marker_count() const;
  std::size_t marker_count(std::size_t b) const { return templates[template_id[b]].size(); }

  // Adds a template (e.g. sphere_markers(a, 0.7)) and returns its id.
  std::int32_t add_template(MarkerTemplate t);
  // Adds a body using template `tid` and returns its index. Pre: tid is a valid template id.
  std::size_t add_body(std::int32_t tid, const Vec3& c, const Vec3& v = {0.0, 0.0, 0.0},
                       const Vec3& w = {0.0, 0.0, 0.0}, const Mat3& r = identity_rotation());
  void set_state(std::size_t b, const Vec3& c, const Mat3& r, const Vec3& v, const Vec3& w);
};

// Writes position, u_target, area and body of every marker from the bodies' current state and
// resizes `m` to bodies.marker_count() (allocation only when the count grows). Does not touch
// u_interp or force. Parallel over bodies; the result does not depend on the thread count.
void pose_markers(const RigidBodies& bodies, MarkerSet& m);
// The same for the markers of bodies [first, last) only, serially (for a caller that poses each
// body where it uses it). Pre: m.size() == bodies.marker_count().
void pose_markers(const RigidBodies& bodies, MarkerSet& m, std::size_t first, std::size_t last);
// Body b's markers alone, posed into `out` (resized to the body's marker count; marker k of the
// body at index k): the same values pose_markers writes at marker_begin[b] + k. For a caller that
// forces one body at a time on a scratch set that stays in cache (the coupled step's spheres).
void pose_body_into(const RigidBodies& bodies, std::size_t b, MarkerSet& out);

// Hydrodynamic force and torque on each body (about its centre): the reaction of the marker forces,
// F_b = -Σ_l F_l ΔV_l and T_b = -Σ_l (X_l - c_b) × F_l ΔV_l over the body's markers, ΔV_l = A_l h
// (the paper: "adding up ... the forces needed to maintain no-slip provides us with the (opposite)
// force the fluid exerts"). Each body is summed serially in marker order, so the result is the same
// bits for every thread count.
struct BodyLoads {
  std::array<std::vector<double>, 3> force;
  std::array<std::vector<double>, 3> torque;
};
void body_loads(const RigidBodies& bodies, const MarkerSet& m, double spacing, BodyLoads& out);
// The loads of bodies [first, last) only, into `out` already sized for all the bodies (the others'
// entries are left as they are).
void body_loads(const RigidBodies& bodies, const MarkerSet& m, double spacing, BodyLoads& out,
                std::size_t first, std::size_t last);
// The load of body b alone, from its markers at [first, first + marker_count(b)) of `m` (its place
// in the full marker set, or 0 in a set that pose_body_into filled), into out's entry b: the same
// sums, in the same order, as body_loads.
void body_load(const RigidBodies& bodies, std::size_t b, const MarkerSet& m, std::size_t first,
               double spacing, BodyLoads& out);

} // namespace lbmix::ibm
