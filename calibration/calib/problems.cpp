#include "calibration/calib/problems.hpp"

#include "calibration/calib/calibrate.hpp"

#include <cstdio>

namespace calidem::calib {

std::string mc_name(double mc) {
  char b[32];
  std::snprintf(b, sizeof b, "mc_%g", mc);
  return b;
}

std::vector<Problem> make_problems(const Study& s) {
  const auto coordinates_for = [&](const std::vector<std::size_t>& mcs) {
    std::vector<Coordinate> c;
    for (std::size_t p = 0; p < s.free.size(); ++p)
      if (!s.free[p].per_moisture) c.push_back({p, std::nullopt});
    for (const std::size_t m : mcs)
      for (std::size_t p = 0; p < s.free.size(); ++p)
        if (s.free[p].per_moisture) c.push_back({p, m});
    return c;
  };
  std::vector<Problem> out;
  if (s.joint()) {
    Problem p{"joint", {}, {}};
    for (std::size_t m = 0; m < s.moisture.size(); ++m) p.mcs.push_back(m);
    p.coordinates = coordinates_for(p.mcs);
    out.push_back(p);
  } else {
    for (std::size_t m = 0; m < s.moisture.size(); ++m)
      out.push_back({mc_name(s.moisture[m].mc_percent), {m}, coordinates_for({m})});
  }
  return out;
}

lab::ContactSpec parameters_at(const Study& s, const Problem& p, std::size_t mc,
                               const std::vector<double>& x) {
  std::vector<Setting> values;
  for (std::size_t i = 0; i < p.coordinates.size(); ++i) {
    const Coordinate& co = p.coordinates[i];
    if (co.mc && *co.mc != mc) continue;
    const FreeParameter& f = s.free[co.parameter];
    values.push_back({f.parameter, from_unit(f, x[i])});
  }
  values.insert(values.end(), s.fixed_derived.begin(), s.fixed_derived.end());
  return with_values(s.fixed, values);
}

std::string describe_point(const Study& s, const Problem& p, const std::vector<double>& x) {
  std::string out;
  for (std::size_t i = 0; i < p.coordinates.size(); ++i) {
    const Coordinate& co = p.coordinates[i];
    const FreeParameter& f = s.free[co.parameter];
    std::string name = f.name;
    if (co.mc && p.mcs.size() > 1) name += "@" + mc_name(s.moisture[*co.mc].mc_percent);
    char b[64];
    std::snprintf(b, sizeof b, " %.4g", from_unit(f, x[i]));
    out += (out.empty() ? "" : ", ") + name + b;
  }
  return out;
}

} // namespace calidem::calib
