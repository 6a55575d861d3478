// Stability at the tank's viscosity (issue: fluid library). A decaying, under-resolved 3-D
// Taylor-Green vortex (Brachet et al. 1983 initial field) with U0 = 0.1 on N^3 cells and
// nu = 0.003 (tau = 0.509; Re = U0 N / nu = 2133 for N = 64): a stable operator runs the whole
// time without NaN and, the flow being unforced, without its kinetic energy ever rising.
//
// Usage: lbm_stability [--size N] [--steps S] [--collision bgk|trt|mrt] [--magic L] [--nu NU]
//                      [--u0 U] [--every K] [--s-q S] [--s-m S] [--json FILE]
// Exit code 0: stable and monotone; 3: NaN or energy growth; 2: bad input.
#include "lbm/lattice.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>

using namespace lbmix::lbm;

int main(int argc, char** argv) {
  int n = 64, steps = 20000, every = 50;
  double nu = 0.003, u0 = 0.1, magic = 3.0 / 16.0, s_q = 0.0, s_m = 0.0;
  std::string collision = "trt", json;
  for (int i = 1; i < argc; ++i) {
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "option %s needs a value\n", argv[i]);
        std::exit(2);
      }
      return argv[++i];
    };
    const std::string a = argv[i];
    if (a == "--size")
      n = std::stoi(next());
    else if (a == "--steps")
      steps = std::stoi(next());
    else if (a == "--collision")
      collision = next();
    else if (a == "--magic")
      magic = std::stod(next());
    else if (a == "--nu")
      nu = std::stod(next());
    else if (a == "--s-q")
      s_q = std::stod(next());
    else if (a == "--s-m")
      s_m = std::stod(next());
    else if (a == "--u0")
      u0 = std::stod(next());
    else if (a == "--every")
      every = std::stoi(next());
    else if (a == "--json")
      json = next();
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  LatticeConfig cfg;
  cfg.size = {n, n, n};
  cfg.with_force = false;
  cfg.store_velocity = false;
  try {
    cfg.collision.kind = collision_from_string(collision);
    cfg.collision.tau = tau_from_viscosity(nu);
    cfg.collision.magic = magic;
    cfg.collision.mrt.s_q = s_q;
    cfg.collision.mrt.s_m = s_m;
    validate(cfg);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  Lattice<double> lat(cfg);
  const double k = 2 * M_PI / n;
  lat.initialise([&](int x, int y, int z) {
    const double X = k * (x + 0.5), Y = k * (y + 0.5), Z = k * (z + 0.5);
    const double p = u0 * u0 / 16.0 * (std::cos(2 * X) + std::cos(2 * Y)) * (std::cos(2 * Z) + 2.0);
    return Macroscopic<double>{
        1.0 + 3.0 * p,
        {u0 * std::sin(X) * std::cos(Y) * std::cos(Z), -u0 * std::cos(X) * std::sin(Y) * std::cos(Z), 0.0}};
  });
  std::printf("3-D Taylor-Green: %d^3, %s, nu = %g (tau = %.5f), U0 = %g, Re = %.0f, %d steps\n", n,
              collision.c_str(), nu, cfg.collision.tau, u0, u0 * n / nu, steps);
  const double e0 = lat.kinetic_energy();
  double prev = e0, max_rise = 0.0;
  int failed_at = -1;
  bool rose = false;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 1; s <= steps; ++s) {
    lat.step();
    if (s % every == 0 || s == steps) {
      const double e = lat.kinetic_energy();
      if (!std::isfinite(e)) {
        failed_at = s;
        break;
      }
      if (e > prev) {
        rose = true;
        max_rise = std::max(max_rise, (e - prev) / e0);
      }
      prev = e;
      if (s % (every * 40) == 0)
        std::printf("  step %6d  E/E0 = %.6f\n", s, e / e0);
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const bool stable = failed_at < 0;
  std::printf("%s: %s%s; final E/E0 = %.6f, largest energy rise %.3e E0, %.1f s\n", collision.c_str(),
              stable ? "stable" : "blew up", stable ? "" : (" at step " + std::to_string(failed_at)).c_str(),
              stable ? prev / e0 : NAN, max_rise, wall);
  if (!json.empty()) {
    std::ofstream os(json);
    os << "{\n  \"collision\": \"" << collision << "\",\n  \"size\": " << n << ",\n  \"nu\": " << nu
       << ",\n  \"u0\": " << u0 << ",\n  \"re\": " << u0 * n / nu << ",\n  \"steps\": " << steps
       << ",\n  \"stable\": " << (stable ? "true" : "false") << ",\n  \"failed_at_step\": " << failed_at
       << ",\n  \"energy_rose\": " << (rose ? "true" : "false")
       << ",\n  \"max_energy_rise_over_e0\": " << max_rise
       << ",\n  \"final_energy_over_e0\": " << (stable ? prev / e0 : -1.0) << ",\n  \"wall_s\": " << wall
       << "\n}\n";
  }
  return stable && !rose ? 0 : 3;
}
