#include "calibration/calib/map_fit.hpp"

#include "dem/input_error.hpp"
#include "dem/param_fields.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

namespace calidem::calib {

using dem::InputError;

namespace {

double r2_of(const std::vector<MapPoint>& pts, double sse) {
  double mean = 0;
  for (const auto& p : pts) mean += p.surface_energy / double(pts.size());
  double sst = 0;
  for (const auto& p : pts) sst += (p.surface_energy - mean) * (p.surface_energy - mean);
  return sst > 0 ? 1 - sse / sst : (sse == 0 ? 1 : 0);
}

// For a fixed b the best a is linear least squares; returns (a, sse) with a clamped at >= 0.
std::pair<double, double> best_a(const std::vector<MapPoint>& pts, double b) {
  double gg = 0, gy = 0;
  for (const auto& p : pts) {
    const double g = 1 - std::exp(-p.mc_percent / b);
    gg += g * g;
    gy += g * p.surface_energy;
  }
  const double a = gg > 0 ? std::max(0.0, gy / gg) : 0;
  double sse = 0;
  for (const auto& p : pts) {
    const double r = a * (1 - std::exp(-p.mc_percent / b)) - p.surface_energy;
    sse += r * r;
  }
  return {a, sse};
}

} // namespace

nlohmann::json SurfaceEnergyMap::to_json() const {
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : points)
    pts.push_back({{"mc_percent", p.mc_percent}, {"surface_energy_J_m2", p.surface_energy}});
  return {{"format", "calidem-surface-energy-map"},
          {"format_version", 1},
          {"points", pts},
          {"supported_mc_percent", {mc_min, mc_max}},
          {"linear",
           {{"form", "gamma = slope mc + intercept"},
            {"slope_J_m2_per_percent", slope},
            {"intercept_J_m2", intercept},
            {"r2", linear_r2}}},
          {"saturating",
           {{"form", "gamma = a (1 - exp(-mc / b))"},
            {"a_J_m2", a},
            {"b_percent", b},
            {"r2", saturating_r2},
            {"b_at_search_bound", b_at_bound}}}};
}

SurfaceEnergyMap fit_surface_energy_map(const std::vector<MapPoint>& points) {
  SurfaceEnergyMap m;
  m.points = points;
  std::sort(m.points.begin(), m.points.end(),
            [](const MapPoint& x, const MapPoint& y) { return x.mc_percent < y.mc_percent; });
  if (m.points.size() < 2 || m.points.front().mc_percent == m.points.back().mc_percent)
    throw InputError("map", "needs surface energies at two or more distinct moisture contents");
  for (const auto& p : m.points)
    if (!(p.mc_percent >= 0) || !std::isfinite(p.surface_energy))
      throw InputError("map", "moisture contents must be >= 0 and surface energies finite");
  m.mc_min = m.points.front().mc_percent;
  m.mc_max = m.points.back().mc_percent;
  // Line: least squares with Eigen.
  const auto n = static_cast<Eigen::Index>(m.points.size());
  Eigen::MatrixXd A(n, 2);
  Eigen::VectorXd y(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, 0) = m.points[std::size_t(i)].mc_percent;
    A(i, 1) = 1;
    y(i) = m.points[std::size_t(i)].surface_energy;
  }
  const Eigen::VectorXd c = A.colPivHouseholderQr().solve(y);
  m.slope = c(0);
  m.intercept = c(1);
  m.linear_r2 = r2_of(m.points, (A * c - y).squaredNorm());
  // Saturating: a in closed form for each b; b by a log grid then golden-section refinement over
  // [mc_max / 100, 100 mc_max] (deterministic, no start point to choose).
  const double lo = std::log(std::max(m.mc_max, 1e-6) / 100), hi = std::log(std::max(m.mc_max, 1e-6) * 100);
  const int grid = 400;
  int best = 0;
  double best_sse = INFINITY;
  for (int i = 0; i <= grid; ++i) {
    const double sse = best_a(m.points, std::exp(lo + (hi - lo) * i / grid)).second;
    if (sse < best_sse) best_sse = sse, best = i;
  }
  double l = lo + (hi - lo) * std::max(0, best - 1) / grid,
         r = lo + (hi - lo) * std::min(grid, best + 1) / grid;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 100; ++it) {
    const double m1 = r - phi * (r - l), m2 = l + phi * (r - l);
    if (best_a(m.points, std::exp(m1)).second < best_a(m.points, std::exp(m2)).second)
      r = m2;
    else
      l = m1;
  }
  m.b = std::exp(0.5 * (l + r));
  const auto [a, sse] = best_a(m.points, m.b);
  m.a = a;
  m.saturating_r2 = r2_of(m.points, sse);
  m.b_at_bound = best == 0 || best == grid;
  return m;
}

std::vector<MapPoint> map_points_from_report(const nlohmann::json& r, const std::string& where) {
  if (!r.contains("moisture") || !r["moisture"].is_array())
    throw InputError(where + ".moisture", "missing: not a calibration report");
  std::vector<MapPoint> pts;
  for (std::size_t i = 0; i < r["moisture"].size(); ++i) {
    const auto& m = r["moisture"][i];
    const std::string at = where + ".moisture[" + std::to_string(i) + "]";
    if (!m.contains("mc_percent") || !m.contains("parameters") ||
        !m["parameters"].contains("surface_energy_J_m2"))
      throw InputError(at, "needs mc_percent and parameters.surface_energy_J_m2");
    pts.push_back({m["mc_percent"].get<double>(), m["parameters"]["surface_energy_J_m2"].get<double>()});
  }
  return pts;
}

SurfaceEnergyMap read_map(const nlohmann::json& j, const std::string& where) {
  const std::string format = j.value("format", std::string());
  if (format == "calidem-calibration-report") return fit_surface_energy_map(map_points_from_report(j, where));
  if (format != "calidem-surface-energy-map")
    throw InputError(where + ".format",
                     "must be a calibration report or a surface-energy map, got \"" + format + "\"");
  std::vector<MapPoint> pts;
  for (const auto& p : j.at("points"))
    pts.push_back({p.at("mc_percent").get<double>(), p.at("surface_energy_J_m2").get<double>()});
  // Refit from the points: the coefficients are a function of them, so they cannot disagree.
  return fit_surface_energy_map(pts);
}

Prediction predict_surface_energy(const SurfaceEnergyMap& m, const std::string& form, double mc,
                                  bool extrapolate) {
  if (!std::isfinite(mc) || mc < 0) throw InputError("--mc", "must be a moisture content >= 0 percent");
  Prediction p;
  p.extrapolated = mc < m.mc_min || mc > m.mc_max;
  if (p.extrapolated && !extrapolate)
    throw InputError("--mc", "moisture content " + dem::format_number(mc) +
                                 " % is outside the calibrated range [" + dem::format_number(m.mc_min) +
                                 ", " + dem::format_number(m.mc_max) +
                                 "] %; pass --extrapolate 1 to predict anyway");
  if (form == "linear")
    p.surface_energy = m.slope * mc + m.intercept;
  else if (form == "saturating")
    p.surface_energy = m.a * (1 - std::exp(-mc / m.b));
  else
    throw InputError("--form", "must be \"saturating\" or \"linear\"");
  return p;
}

} // namespace calidem::calib
