#include "particles/bed_generator.hpp"

#include "particles/equations_of_motion.hpp"
#include "particles/hard_sphere_events.hpp"
#include "particles/placement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace lbmix::particles {

namespace {
// Volume of the part of a sphere (centre height zc, radius a) between heights z1 < z2.
double slab_volume(double zc, double a, double z1, double z2) {
  const double u1 = std::max(z1 - zc, -a);
  const double u2 = std::min(z2 - zc, a);
  if (!(u2 > u1))
    return 0.0;
  auto prim = [a](double u) { return a * a * u - u * u * u / 3.0; };
  return std::numbers::pi * (prim(u2) - prim(u1));
}
} // namespace

BedMeasures measure_bed(const SphereSet& s, const Box& box) {
  BedMeasures m;
  if (s.size() == 0)
    return m;
  const double floor = box.lo[2];
  const double a_max = s.max_radius();
  int nb[2];
  for (int k = 0; k < 2; ++k)
    nb[k] = std::max(1, static_cast<int>(std::lround(box.length(k) / (2.0 * a_max))));
  std::vector<double> top(static_cast<std::size_t>(nb[0]) * nb[1], 0.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    int b[2];
    for (int k = 0; k < 2; ++k)
      b[k] = std::clamp(static_cast<int>(std::floor((s.position[i][k] - box.lo[k]) / box.length(k) * nb[k])),
                        0, nb[k] - 1);
    double& t = top[static_cast<std::size_t>(b[0] + nb[0] * b[1])];
    const double zt = s.position[i][2] + s.radius[i] - floor;
    t = std::max(t, zt);
    m.max_top = std::max(m.max_top, zt);
  }
  double sum = 0.0;
  for (double t : top)
    sum += t;
  m.bed_height = sum / static_cast<double>(top.size());
  const double area = box.length(0) * box.length(1);
  m.packing_fraction = m.bed_height > 0.0 ? solid_volume(s) / (area * m.bed_height) : 0.0;
  const double z1 = floor + 2.0 * a_max;
  const double z2 = floor + m.bed_height - 2.0 * a_max;
  if (z2 > z1) {
    double v = 0.0;
    for (std::size_t i = 0; i < s.size(); ++i)
      v += slab_volume(s.position[i][2], s.radius[i], z1, z2);
    m.interior_packing_fraction = v / (area * (z2 - z1));
  }
  return m;
}

BedResult generate_bed(const BedConfig& cfg) {
  if (cfg.kinds.empty())
    throw std::invalid_argument("BedConfig.kinds: at least one kind is needed");
  if (cfg.box.periodic[2])
    throw std::invalid_argument("BedConfig.box: the z axis must be walled (the floor is box.lo.z)");
  if (!(cfg.initial_packing_fraction > 0.0 && cfg.initial_packing_fraction < 0.38))
    throw std::invalid_argument("BedConfig.initial_packing_fraction: must be in (0, 0.38)");
  if (!(cfg.damping >= 0.0 && cfg.damping < 1.0))
    throw std::invalid_argument("BedConfig.damping: must be in [0, 1)");
  double fsum = 0.0;
  for (const auto& k : cfg.kinds) {
    if (!(k.radius > 0.0 && k.density > 0.0 && k.fraction >= 0.0))
      throw std::invalid_argument("BedConfig.kinds: radius and density must be > 0, fraction >= 0");
    fsum += k.fraction;
  }
  if (!(fsum > 0.0))
    throw std::invalid_argument("BedConfig.kinds: fractions must not all be zero");

  // 1. Kind per sphere: rounded cumulative counts, then shuffled.
  Random rng(cfg.seed);
  std::vector<std::size_t> kind_of;
  kind_of.reserve(cfg.spheres);
  double cum = 0.0;
  for (std::size_t k = 0; k < cfg.kinds.size(); ++k) {
    cum += cfg.kinds[k].fraction / fsum;
    const auto upto = k + 1 == cfg.kinds.size()
                          ? cfg.spheres
                          : static_cast<std::size_t>(std::llround(cum * static_cast<double>(cfg.spheres)));
    while (kind_of.size() < upto)
      kind_of.push_back(k);
  }
  rng.shuffle(kind_of);
  std::vector<double> radii(cfg.spheres);
  double v_solid = 0.0, a_max = 0.0, a_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < cfg.spheres; ++i) {
    radii[i] = cfg.kinds[kind_of[i]].radius;
    v_solid += (4.0 / 3.0) * std::numbers::pi * std::pow(radii[i], 3);
    a_max = std::max(a_max, radii[i]);
    a_min = std::min(a_min, radii[i]);
  }

  // 2. Poured layer.
  const Box& box = cfg.box;
  const double area = box.length(0) * box.length(1);
  const double layer = std::max(v_solid / (area * cfg.initial_packing_fraction), 2.0 * a_max);
  if (layer > box.length(2))
    throw std::invalid_argument("BedConfig.box: the poured layer (" + std::to_string(layer) +
                                ") is higher than the box");
  const Eigen::Vector3d lo = box.lo;
  Eigen::Vector3d hi = box.hi;
  hi[2] = box.lo[2] + layer;
  const auto x = random_sequential_addition(radii, box, lo, hi, rng);
  BedResult res;
  res.spheres.reserve(cfg.spheres);
  for (std::size_t i = 0; i < cfg.spheres; ++i) {
    const auto& k = cfg.kinds[kind_of[i]];
    res.spheres.add(x[i], k.radius, k.density, k.type);
  }

  // 3. Settling (g = 1 in the internal time unit).
  EventConfig ec;
  ec.model = cfg.model;
  HardSphereEvents events(box, ec);
  const double dt = cfg.dt_over_time_scale * std::sqrt(a_max);
  const Eigen::Vector3d g(0.0, 0.0, -1.0);
  SphereSet& s = res.spheres;
  double mean_z_window = std::numeric_limits<double>::infinity();
  const double keep = 1.0 - cfg.damping;
  const double rest = cfg.rest_height_change_over_radius * a_min;
  for (int step = 1; step <= cfg.max_steps; ++step) {
    apply_acceleration(s, dt, g);
    const StepStats st = events.advance_with_collisions(s, dt);
    res.collisions += st.sphere_events + st.wall_events;
    for (std::size_t i = 0; i < s.size(); ++i) {
      s.velocity[i] *= keep;
      s.angular_velocity[i] *= keep;
    }
    res.steps = step;
    if (step % cfg.rest_window == 0) {
      double mean_z = 0.0;
      for (std::size_t i = 0; i < s.size(); ++i)
        mean_z += s.position[i][2];
      mean_z /= static_cast<double>(s.size());
      const double change = std::abs(mean_z - mean_z_window);
      mean_z_window = mean_z;
      if (cfg.log)
        *cfg.log << "bed: step " << step << ", mean height " << mean_z - box.lo[2] << ", change over "
                 << cfg.rest_window << " steps " << change << ", collisions " << res.collisions << "\n";
      if (change < rest) {
        res.settled = true;
        break;
      }
    }
  }

  // 4. At rest.
  for (std::size_t i = 0; i < s.size(); ++i) {
    s.velocity[i].setZero();
    s.angular_velocity[i].setZero();
  }
  const BedMeasures m = measure_bed(s, box);
  res.bed_height = m.bed_height;
  res.packing_fraction = m.packing_fraction;
  res.interior_packing_fraction = m.interior_packing_fraction;
  res.max_top = m.max_top;
  return res;
}

} // namespace lbmix::particles
