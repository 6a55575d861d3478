#pragma once
// The pitched-blade turbine (PBT) of Derksen (2012, AIChE J 58:3266, "Flow System") as a rigid
// immersed-boundary body: its geometry, exact volume and exposed area, the signed distance and
// outward normal that the sphere–impeller contact rule needs ("Modeling Approach": overlap of
// sphere and impeller volume, u_r = [u_p - Ω × r]·n with n the outward normal), and a template of
// surface markers about 0.7Δ apart ("the typical spacing between points is 0.7Δ").
//
// Body frame: origin at the impeller centre (the middle of the blades), +z up along the shaft.
// Three kinds of part, all solid:
//   blade k (k = 0 .. n-1): a flat plate (a box) at azimuth θ_k = 2πk/n with, in terms of the
//     radial, azimuthal and vertical unit vectors e_r, e_θ, e_z of θ_k,
//       radial extent  0 ≤ ρ ≤ D/2 along e_r            (the root, at the axis, lies in the hub),
//       width W        along w = -cos α e_θ + sin α e_z  (s ∈ [-W/2, W/2]; s = +W/2 is the leading edge),
//       thickness t    along p = +sin α e_θ + cos α e_z  (m ∈ [-t/2, t/2]),
//     so a blade point is ρ e_r + s w + m p, and α (the pitch, 45°) is the angle between the
//     blade plane and the horizontal. D is measured along the blade centre line; the outer tip
//     corners lie at √((D/2)² + c_u²) from the axis, c_u = (W cos α + t sin α)/2 (0.506 D for the
//     standard blade), which is also the radius of the bounding cylinder for the fast rejection.
//   hub: a cylinder of diameter d_h, height h_h, centred on the origin (|z| ≤ h_h/2).
//   shaft: a cylinder of diameter d_s from z = 0 (its bottom lies inside the hub, so no face is
//     shared with the hub) up to z = shaft_top (the lid: H/2 above the centre in the tank).
//
// Pumping direction. The impeller turns with Ω = -Ω e_z (clockwise seen from the top, the paper's
// Fig. 1), so a blade point at ρ e_r moves with Ω × ρ e_r = -Ωρ e_θ: the edge at s = +W/2 leads.
// With w as above the leading edge is the UPPER edge, and the face that advances into the fluid
// (the pressure face m = -t/2) has outward normal -p = -sin α e_θ - cos α e_z: it faces forward
// and DOWN. Like a propeller blade at positive angle of attack, that face pushes the fluid ahead
// of it along its normal, i.e. downward (an inclined plate moving in -e_θ deflects the fluid it
// meets towards -e_z); the suction face m = +t/2 faces backward and up. Down-pumping, as the
// paper's impeller ("rotational direction such that it pumps downward"). The test
// PitchedBladeTurbine.PressureFaceLeadsAndFacesDown checks this geometrically.
//
// Dimensions. The paper gives D = 2L/5, the blade thickness 0.021 D, four blades at 45° and the
// volume of impeller plus shaft V_i = 0.0018 L³; its Fig. 1 (hub, blade width, shaft) is not in
// the text. We take a standard PBT: blade width W = D/5 (the common W/D = 1/5 of pitched-blade
// turbines, measured in the blade plane), a hub of diameter D/5 and height D/5 (it covers the
// blades' projected height W sin α + t cos α = 0.1563 D with 0.022 D to spare above and below, so
// that the hub's top and bottom faces stay clear of the blade edges), and solve the shaft
// diameter for V_i (the shaft runs from the hub to the lid at z = H/2 = 5L/12 above the centre,
// so its length above the hub is 5L/12 - D/10 = 0.9417 D). All lengths scale with L, so
// V_i/L³ = 0.0018 (to round-off) and d_s/D = 0.1423 at every resolution:
//      L     D      W = d_h = h_h   t       d_s     shaft above hub   V_i/L³
//     360   144     28.8            3.024   20.48   135.6             0.0018
//     240    96     19.2            2.016   13.66    90.4             0.0018
//     180    72     14.4            1.512   10.24    67.8             0.0018
//     120    48      9.6            1.008    6.83    45.2             0.0018
// (lattice spacings; derksen2012_turbine(L) gives these, tests/ibm/pitched_blade_turbine_test.cpp
// checks V_i and validation/tank/impeller_markers prints them.) Of V_i, the hub is 22 %, the four
// blades outside the hub 24.5 %, the shaft 53 %. Physically (L = 3 cm, D = 12 mm) that is a 2.4 mm
// hub and a 1.7 mm shaft.
//
// Thin blades. At L = 360 the blade is t = 3.0Δ thick and its two large faces' markers are 3Δ
// apart, as far as the Roma kernel's support (±1.5Δ) reaches: the faces are forced separately. At
// L = 120 (t ≈ 1.0Δ) they are 1Δ apart, their kernel supports overlap, and the blade acts as one
// sheet forced from both faces. Both faces are driven to (nearly) the same rigid velocity, so the
// targets agree, and each multi-direct sweep corrects only part of the slip, so the doubled weight
// does not overshoot. Measured with ibm::direct_forcing (Roma3, 6 sweeps, response 1/2, the rotating
// impeller started in fluid at rest in a periodic box, shaft cut above z = D/4; a one-off
// experiment, the sheet variant is not kept), rms no-slip error before each sweep and after the
// last, as a fraction of the tip speed:
//   L = 120, both faces:           0.57 0.16 0.053 0.026 0.019 0.016 0.015
//   L = 120, one mid-plane sheet:  0.51 0.28 0.16  0.097 0.067 0.051 0.042
//   L = 240, both faces:           0.58 0.26 0.12  0.056 0.028 0.016 0.012
// The two-face blade converges faster than a single sheet would, so every surface carries markers
// at every resolution and there is no thin-blade option. Either way a blade of t ≈ 1Δ is as thick
// hydrodynamically as the kernel makes it (a few Δ), a resolution limit of the reduced tanks.
#include "ibm/rigid_bodies.hpp"

#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

namespace lbmix::ibm {

// The geometry, body frame, lengths in any one unit (lattice spacings in lbmix). Build it with
// derksen2012_turbine or standard_pitched_blade_turbine; validate() states what a usable one is.
struct PitchedBladeTurbine {
  double diameter = 0.0;               // D: twice the radial extent of a blade (axis to tip face)
  int blade_count = 4;                 // n
  double pitch = std::numbers::pi / 4; // α: angle between blade plane and horizontal, radians
  double blade_width = 0.0;            // W: in the blade plane, perpendicular to the radial direction
  double blade_thickness = 0.0;        // t
  double hub_diameter = 0.0;           // d_h
  double hub_height = 0.0;             // h_h, centred on z = 0
  double shaft_diameter = 0.0;         // d_s
  double shaft_top = 0.0;              // body-frame z where the shaft ends (the lid)

  // Vertical extent of a blade, W sin α + t cos α (blades lie in |z| ≤ half of it).
  double blade_projected_height() const;
  // Largest distance of a blade point from the axis, √((D/2)² + c_u²).
  double tip_radius() const;
  // Throws std::invalid_argument naming the first violated condition. Conditions (what the exact
  // volume, area and marker layout assume): positive sizes; 2 ≤ n ≤ 16; 0 < α < π/2; t < W; the
  // blade cross-section fits in the hub (c_u < d_h/2, projected height < h_h), so that every root
  // lies inside the hub and the hub's top and bottom faces are free; blades meet one another only
  // inside the hub (t / (2 sin α sin²(π/n)) < d_h/2, the largest distance from the axis of a point
  // shared by two neighbouring plates); d_h < D; d_s < d_h; shaft_top > h_h/2.
  void validate() const;
};

// Four blades at 45° with the standard proportions above: W = D/5, t = 0.021 D, d_h = h_h = D/5.
PitchedBladeTurbine standard_pitched_blade_turbine(double diameter, double shaft_diameter, double shaft_top);

// `g` with the shaft diameter that makes pitched_blade_turbine_volume = target_volume (the shaft is
// the only part whose volume depends on d_s, as π d_s²/4 · (shaft_top - h_h/2)). Throws
// std::invalid_argument if that needs d_s ≤ 0 or d_s ≥ d_h.
PitchedBladeTurbine with_shaft_for_volume(PitchedBladeTurbine g, double target_volume);

// The impeller of Derksen (2012) in a tank of side L: D = 2L/5, standard proportions, the shaft up to
// the lid at z = H/2 = 5L/12 above the impeller centre, and V_i = 0.0018 L³ (the paper's value).
PitchedBladeTurbine derksen2012_turbine(double tank_side);

// Volume of the union of blades, hub and shaft, closed form. The blade volume outside the hub is
// W t D/2 - ∫ g(u) √(R_h² - u²) du, with g the vertical chord of the blade cross-section at
// horizontal offset u (a trapezoid) and R_h = d_h/2; the shaft counts from the hub top.
double pitched_blade_turbine_volume(const PitchedBladeTurbine& g);

// Exposed (wetted) surface area of the union, closed form, by surface; the shaft's top cap is the
// lid and not counted. Cut-outs: the blades' faces inside the hub, the blades' footprints on the
// hub side (∫ g(u) R_h / √(R_h² - u²) du each) and the shaft's cross-section on the hub top.
struct ImpellerArea {
  double blade_faces = 0.0; // pressure and suction faces of all blades
  double blade_edges = 0.0; // leading and trailing edge faces
  double blade_tips = 0.0;  // the faces at ρ = D/2
  double hub_side = 0.0;
  double hub_bottom = 0.0;
  double hub_top = 0.0; // the annulus outside the shaft
  double shaft_side = 0.0;
  double total() const;
};
ImpellerArea pitched_blade_turbine_area(const PitchedBladeTurbine& g);

enum class ImpellerPart : std::uint8_t { blade, hub, shaft };

// Result of a distance query: signed distance (positive outside), outward unit normal at the
// nearest surface point (body frame, or lab frame from the *_lab queries) and the part it is on.
struct ImpellerSurfacePoint {
  double distance = 0.0;
  Vec3 normal{0.0, 0.0, 1.0};
  ImpellerPart part = ImpellerPart::hub;
  int blade = -1; // blade index when part == blade
};

// Distance queries, precomputed from a validated geometry. Queries allocate nothing and take a few
// hundred floating-point operations (six small boxes and cylinders); they are meant for every
// sphere centre near the impeller each time step.
//
// The signed distance is the minimum over the parts of each part's exact signed distance (box:
// the standard box distance; cylinders: the same in (ρ, z)). Outside the body that is the exact
// distance to the union's surface. Inside it is -max over parts of the depth in that part, which
// has the right sign and never exceeds the true depth (a point deep in the hub near a blade root
// is deeper in the union than in either part); the normal is then that of the nearest face of the
// deepest part. Outside, the normal is (x - nearest point)/distance, i.e. the gradient of the
// distance, which is also the contact normal at edges and corners. On the surface (distance 0)
// it is the face normal.
class PitchedBladeTurbineShape {
public:
  explicit PitchedBladeTurbineShape(const PitchedBladeTurbine& g); // validates g
  const PitchedBladeTurbine& geometry() const { return g_; }

  // Body-frame queries.
  ImpellerSurfacePoint closest(const Vec3& x) const;
  double signed_distance(const Vec3& x) const { return closest(x).distance; }
  // Fast rejection: false guarantees that x is farther than `margin` from the body (it tests the
  // bounding cylinders of rotor, radius max(tip radius, d_h/2) and |z| ≤ h_h/2, and of the shaft).
  bool near(const Vec3& x, double margin) const;

  // Lab-frame queries for a body at centre c with orientation R (body → lab, rotation_about_axis;
  // for the tank R = rotation_about_axis({0, 0, 1}, -2πN t)): x_b = Rᵀ(x - c), normal R n_b.
  ImpellerSurfacePoint closest_lab(const Vec3& x, const Vec3& c, const Mat3& R) const;
  bool near_lab(const Vec3& x, const Vec3& c, const Mat3& R, double margin) const;

private:
  struct Plate {
    Vec3 radial, width, normal; // e_r, w, p of one blade
  };
  PitchedBladeTurbine g_;
  std::vector<Plate> plates_; // filled once in the constructor
  double half_length_, half_width_, half_thickness_;
  double hub_radius_, hub_half_height_, shaft_radius_, shaft_half_length_, shaft_centre_;
  double blade_radius_, blade_half_height_; // bounding cylinder of the blades
  double rotor_radius_;                     // of blades and hub
};

// Marker template of the exposed surface. Each face is laid out in its own coordinates over its
// exposed part, whose boundary with the other parts is known in closed form, so that no marker lies
// inside another part (the markers of one part inside another are never generated rather than
// generated and dropped) and markers reach up to the junctions:
//   blade pressure/suction faces: rows across the width (round(W/s) of them), each row filled
//     along ρ from the hub surface to the tip; blade leading/trailing edge faces the same with
//     rows across the thickness; blade tips a W × t grid;
//   hub side: rows in z; each row's circle, less the blades' footprints, in arcs of equal steps;
//   hub bottom (a disc) and hub top (the annulus outside the shaft): concentric rings;
//   shaft side: a (φ, z) grid from the hub top to shaft_top (the lid is a wall of the fluid grid,
//     so the shaft's top cap carries no markers).
// Steps are the face's length divided by round(length/spacing) (at least one), markers at the
// steps' centres, so neighbours lie about `spacing` apart and markers half a step from each edge.
// Each marker's area weight is its own cell's area (a row's exposed length × row width / count),
// so Σ area equals the exposed area (pitched_blade_turbine_area) up to the midpoint rule over the
// rows (a fraction of a percent; tests check it per surface).
// With spacing 0.7 (validation/tank/impeller_markers):
//   L = 360: 55 484 markers, Σ area 27 348 (closed form 27 349), nearest neighbour min/mean/max
//            0.31/0.685/0.713;  L = 120: 6 188 markers, 0.35/0.670/0.713.
// No nearest neighbour is farther than 1.02 spacings; the closer pairs sit across edges (half a step from
// each face, about 0.5 at a right angle) and where a blade face meets the hub side at 45° (down to 0.31).
enum class ImpellerSurface : std::uint8_t {
  blade_pressure_face, // m = -t/2, faces forward and down
  blade_suction_face,  // m = +t/2
  blade_leading_edge,  // s = +W/2
  blade_trailing_edge, // s = -W/2
  blade_tip,           // ρ = D/2
  hub_side,
  hub_bottom,
  hub_top,
  shaft_side,
};
struct ImpellerMarkers {
  MarkerTemplate markers;               // body-frame positions (relative to the centre), areas
  std::vector<ImpellerSurface> surface; // the face each marker lies on
  std::vector<std::int8_t> blade;       // blade index, -1 on hub and shaft
  std::size_t size() const { return markers.size(); }
};
// Pre: g valid, spacing > 0 (0.7 in lattice spacings, the paper's).
ImpellerMarkers pitched_blade_turbine_markers(const PitchedBladeTurbine& g, double spacing = 0.7);

} // namespace lbmix::ibm
