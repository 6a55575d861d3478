// Writes the IB marker template of the tank's pitched-blade turbine (Derksen 2012; geometry and
// choices in ibm/pitched_blade_turbine.hpp) as CSV, body frame, and prints the dimensions, the
// volume V_i/L³ (the paper: 0.0018), the exposed area against Σ marker area, and the markers'
// nearest-neighbour spacing. plot_impeller.py draws the CSV from the top and from the side.
//
// Usage: impeller_markers [--tank-side L] [--spacing S] [--out FILE] [--json FILE]
// CSV columns: x, y, z (lattice spacings, origin at the impeller centre, +z up), area, part (blade
// index 0..n-1, n = hub, n+1 = shaft), surface (the face, as in ibm::ImpellerSurface).
#include "ibm/marker_spacing.hpp"
#include "ibm/pitched_blade_turbine.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

using namespace lbmix::ibm;

namespace {

constexpr std::array<const char*, 9> surface_names = {
    "blade_pressure_face", "blade_suction_face", "blade_leading_edge", "blade_trailing_edge",
    "blade_tip",           "hub_side",           "hub_bottom",         "hub_top",
    "shaft_side"};

int part_of(const ImpellerMarkers& m, std::size_t l, int blades) {
  if (m.blade[l] >= 0)
    return m.blade[l];
  const auto s = m.surface[l];
  return s == ImpellerSurface::shaft_side ? blades + 1 : blades;
}

} // namespace

int main(int argc, char** argv) {
  CLI::App app{"Marker template of the tank's pitched-blade turbine (CSV) and its statistics"};
  double tank_side = 360.0, spacing = 0.7;
  std::string out, json;
  app.add_option("--tank-side", tank_side, "tank side L in lattice spacings (D = 0.4 L)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--spacing", spacing, "marker spacing in lattice spacings")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--out", out, "CSV file (default impeller_markers_L<L>.csv)");
  app.add_option("--json", json, "write the key figures to this JSON file");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (out.empty())
    out = "impeller_markers_L" + std::to_string(static_cast<long>(tank_side)) + ".csv";

  const PitchedBladeTurbine g = derksen2012_turbine(tank_side);
  const double L3 = tank_side * tank_side * tank_side;
  const double volume = pitched_blade_turbine_volume(g);
  const ImpellerArea area = pitched_blade_turbine_area(g);
  const ImpellerMarkers m = pitched_blade_turbine_markers(g, spacing);

  std::printf("tank side L = %g, D = %g, blades %d at %g deg\n", tank_side, g.diameter, g.blade_count,
              g.pitch * 180.0 / 3.141592653589793);
  std::printf("blade width W = %.4g, thickness t = %.4g, projected height %.4g, tip radius %.4g\n",
              g.blade_width, g.blade_thickness, g.blade_projected_height(), g.tip_radius());
  std::printf(
      "hub diameter %.4g, height %.4g; shaft diameter %.4g (%.4f D), top z = %.4g (%.4g above the hub)\n",
      g.hub_diameter, g.hub_height, g.shaft_diameter, g.shaft_diameter / g.diameter, g.shaft_top,
      g.shaft_top - 0.5 * g.hub_height);
  std::printf("V_i = %.6g = %.6f L^3 (paper 0.0018)\n", volume, volume / L3);

  // Σ area per surface against the closed form.
  std::array<double, surface_names.size()> sum{};
  std::array<std::size_t, surface_names.size()> count{};
  for (std::size_t l = 0; l < m.size(); ++l) {
    sum[static_cast<int>(m.surface[l])] += m.markers.area[l];
    ++count[static_cast<int>(m.surface[l])];
  }
  using S = ImpellerSurface;
  auto s = [&](S x) { return sum[static_cast<int>(x)]; };
  const double exact_total = area.total();
  double marker_total = 0.0;
  for (double a : sum)
    marker_total += a;
  std::printf("%-20s %8s %12s %12s\n", "surface", "markers", "sum area", "exact");
  const std::array<std::pair<const char*, std::pair<double, double>>, 7> rows = {{
      {"blade faces", {s(S::blade_pressure_face) + s(S::blade_suction_face), area.blade_faces}},
      {"blade edges", {s(S::blade_leading_edge) + s(S::blade_trailing_edge), area.blade_edges}},
      {"blade tips", {s(S::blade_tip), area.blade_tips}},
      {"hub side", {s(S::hub_side), area.hub_side}},
      {"hub bottom", {s(S::hub_bottom), area.hub_bottom}},
      {"hub top", {s(S::hub_top), area.hub_top}},
      {"shaft side", {s(S::shaft_side), area.shaft_side}},
  }};
  const std::array<std::size_t, 7> row_count = {
      count[0] + count[1], count[2] + count[3], count[4], count[5], count[6], count[7], count[8]};
  for (std::size_t r = 0; r < rows.size(); ++r)
    std::printf("%-20s %8zu %12.5g %12.5g\n", rows[r].first, row_count[r], rows[r].second.first,
                rows[r].second.second);
  std::printf("%-20s %8zu %12.6g %12.6g (rel. diff %.2e)\n", "total", m.size(), marker_total, exact_total,
              marker_total / exact_total - 1.0);

  const std::vector<double> nn = nearest_neighbour_distances(m.markers);
  const SpacingStats st = spacing_stats(nn);
  const auto below = std::count_if(nn.begin(), nn.end(), [&](double d) { return d < 0.8 * spacing; });
  const auto above = std::count_if(nn.begin(), nn.end(), [&](double d) { return d > 1.1 * spacing; });
  std::printf(
      "nearest neighbour: min %.4f mean %.4f max %.4f (spacing %.3g); %ld below 0.8 s, %ld above 1.1 s\n",
      st.min, st.mean, st.max, spacing, static_cast<long>(below), static_cast<long>(above));

  // Cost of a distance query at sphere centres scattered around the rotor (where contacts happen).
  const PitchedBladeTurbineShape shape(g);
  std::vector<Vec3> probes;
  for (int i = 0; i < 200000; ++i) {
    // A deterministic scatter (golden-ratio sequences) over the rotor's bounding box plus a sphere radius.
    const double a = std::fmod(0.6180339887 * i, 1.0), b = std::fmod(0.7548776662 * i, 1.0),
                 c = std::fmod(0.5698402910 * i, 1.0);
    const double R = g.tip_radius() + 0.015 * tank_side;
    probes.push_back(
        {(2 * a - 1) * R, (2 * b - 1) * R, (2 * c - 1) * (0.5 * g.hub_height + 0.015 * tank_side)});
  }
  const auto t0 = std::chrono::steady_clock::now();
  double checksum = 0.0;
  for (const Vec3& x : probes)
    checksum += shape.closest(x).distance;
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
                    static_cast<double>(probes.size());
  std::printf("closest(): %.0f ns per query around the rotor (checksum %.3g)\n", ns, checksum);

  std::ofstream csv(out);
  if (!csv) {
    std::fprintf(stderr, "cannot write %s\n", out.c_str());
    return 2;
  }
  csv << "x,y,z,area,part,surface\n";
  char line[160];
  for (std::size_t l = 0; l < m.size(); ++l) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%d,%s\n", m.markers.position[0][l],
                  m.markers.position[1][l], m.markers.position[2][l], m.markers.area[l],
                  part_of(m, l, g.blade_count), surface_names[static_cast<int>(m.surface[l])]);
    csv << line;
  }
  std::printf("wrote %s\n", out.c_str());

  if (!json.empty()) {
    std::FILE* f = std::fopen(json.c_str(), "w");
    if (!f) {
      std::fprintf(stderr, "cannot write %s\n", json.c_str());
      return 2;
    }
    std::fprintf(
        f,
        "{\"tank_side\": %g, \"diameter\": %.10g, \"blade_width\": %.10g, \"blade_thickness\": %.10g,\n"
        " \"hub_diameter\": %.10g, \"hub_height\": %.10g, \"shaft_diameter\": %.10g, \"shaft_top\": %.10g,\n"
        " \"volume_over_L3\": %.10g, \"exposed_area\": %.10g, \"marker_area\": %.10g, \"markers\": %zu,\n"
        " \"marker_area_rel_error\": %.6g, \"nn_min\": %.6g, \"nn_mean\": %.6g, \"nn_max\": %.6g}\n",
        tank_side, g.diameter, g.blade_width, g.blade_thickness, g.hub_diameter, g.hub_height,
        g.shaft_diameter, g.shaft_top, volume / L3, exact_total, marker_total, m.size(),
        std::fabs(marker_total / exact_total - 1.0), st.min, st.mean, st.max);
    std::fclose(f);
  }
  return 0;
}
