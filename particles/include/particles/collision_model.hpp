#pragma once
// The two-parameter hard-sphere collision model (restitution e, Coulomb friction mu) of Yamamoto
// et al. (2001, JFM 442:303), as used by the paper for sphere-sphere and sphere-wall events, in the
// impulse form of validation.md §5. Written with inverse masses, w_1 = m_2/(m_1 + m_2) =
// (1/m_1)/(1/m_1 + 1/m_2), so that a wall or an immobile sphere is the limit 1/m_2 = 0.
//
// Sphere-sphere, n = (x_2 - x_1)/|x_2 - x_1|, contact relative velocity
//   G = v_1 - v_2 + (a_1 w_1 + a_2 w_2) × n,   G_t = G - (G·n) n,
// they collide only if G·n > 0. Sticking if |G_t| <= (7/2) mu (1+e) (G·n):
//   J = (1+e)(G·n) n + (2/7) G_t,  v_1' = v_1 - w_1 J,  v_2' = v_2 + w_2 J,
//   omega_k' = omega_k - (5/(7 a_k)) w_k n × G_t            (k = 1, 2),
// which leaves zero tangential slip; otherwise sliding, t = G_t/|G_t|:
//   J = (1+e)(G·n)(n + mu t),  omega_k' = omega_k - (5/(2 a_k)) w_k (1+e)(G·n) mu n × t.
// Post-conditions: the normal contact velocity becomes -e times its incoming value; linear momentum
// and angular momentum about the contact point are conserved; kinetic energy does not increase.
// The 2/7 and 5/2 factors hold for solid homogeneous spheres, I = (2/5) m a^2.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lbmix::particles {

struct CollisionModel {
  double restitution = 1.0; // e in [0, 1]; the paper uses e = 1 throughout
  double friction = 0.0;    // mu >= 0; the paper uses mu = 0.1
};

enum class ContactOutcome { None, Sticking, Sliding };

// One side of a contact: velocities are updated in place. inv_mass = 0 for a wall or immobile sphere.
struct ContactBody {
  Eigen::Vector3d& v;
  Eigen::Vector3d& w;
  double radius;
  double inv_mass;
};

// Carries out the event between bodies 1 and 2 with unit normal n from 1 to 2. Returns None (and
// changes nothing) if they are not approaching (G·n <= 0) or both are immobile.
ContactOutcome collide(const CollisionModel& model, const Eigen::Vector3d& n, ContactBody b1, ContactBody b2);

// Sphere against a fixed plane wall: the limit m_2 -> infinity with wall velocity and spin zero;
// n is the unit normal from the sphere centre toward the wall.
ContactOutcome collide_with_wall(const CollisionModel& model, const Eigen::Vector3d& n, Eigen::Vector3d& v,
                                 Eigen::Vector3d& w, double radius);

} // namespace lbmix::particles
