#include "calibration/report/posterior_samples.hpp"

#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"

#include <cmath>
#include <limits>
#include <sstream>

namespace calidem::report {

namespace {

constexpr const char* format_name = "calidem-posterior-samples";

std::string joined(const std::vector<SampledParameter>& ps, std::string (*field)(const SampledParameter&)) {
  std::string out;
  for (const auto& p : ps) out += (out.empty() ? "" : ",") + field(p);
  return out;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(item);
  return out;
}

} // namespace

void write_posterior_samples(const std::string& path, const std::string& study,
                             const std::vector<ProblemSamples>& problems) {
  dem::io::Hdf5File f = dem::io::Hdf5File::create_in_memory(path);
  dem::io::Hdf5Group root = f.root();
  root.set_attribute("format", format_name);
  root.set_attribute("format_version", 1.0);
  root.set_attribute("study", study);
  root.set_attribute("units", "physical: SI, the unit of each column in its group's units attribute; "
                              "unit_box: the search's coordinate in [0, 1] (log-scaled parameters: of "
                              "the logarithm)");
  for (const ProblemSamples& p : problems) {
    const std::size_t d = p.parameters.size();
    if (p.unit_box.size() != p.rows * d || p.physical.size() != p.rows * d)
      throw std::logic_error("write_posterior_samples: problem " + p.problem + " holds " +
                             std::to_string(p.unit_box.size()) + " values, not rows x parameters");
    dem::io::Hdf5Group g = root.create_group(p.problem);
    g.set_attribute("columns", joined(p.parameters, [](const SampledParameter& s) { return s.parameter; }));
    g.set_attribute("units", joined(p.parameters, [](const SampledParameter& s) { return s.unit; }));
    g.set_attribute("scales", joined(p.parameters, [](const SampledParameter& s) {
                      return std::string(s.log_scale ? "log" : "linear");
                    }));
    std::vector<double> mc, lower, upper;
    for (const auto& s : p.parameters) {
      mc.push_back(s.mc_percent.value_or(std::numeric_limits<double>::quiet_NaN()));
      lower.push_back(s.prior_lower);
      upper.push_back(s.prior_upper);
    }
    g.set_attribute("mc_percent", mc); // NaN: shared
    g.set_attribute("prior_lower", lower);
    g.set_attribute("prior_upper", upper);
    g.set_attribute("walkers", double(p.walkers));
    g.set_attribute("steps", double(p.steps));
    g.set_attribute("burn_in", double(p.burn_in));
    g.set_attribute("thin", double(p.thin));
    g.write_dataset<double>("unit_box", p.unit_box, std::max<std::size_t>(1, d));
    g.write_dataset<double>("physical", p.physical, std::max<std::size_t>(1, d));
  }
  dem::io::write_file_atomically(path, f.image());
}

std::vector<ProblemSamples> read_posterior_samples(const std::string& path) {
  try {
    const dem::io::Hdf5File f = dem::io::Hdf5File::open(path);
    const dem::io::Hdf5Group root = f.root();
    if (!root.has_attribute("format") || root.string_attribute("format") != format_name)
      throw dem::InputError(path + ": /format", std::string("must be \"") + format_name + "\"");
    if (root.double_attribute("format_version") > 1)
      throw dem::InputError(path + ": /format_version", "is newer than this calidem reads (1)");
    std::vector<ProblemSamples> out;
    for (const std::string& name : root.children()) {
      const dem::io::Hdf5Group g = root.open_group(name);
      ProblemSamples p;
      p.problem = name;
      const auto columns = split(g.string_attribute("columns"));
      const auto units = split(g.string_attribute("units"));
      const auto scales = split(g.string_attribute("scales"));
      const auto mc = g.double_array_attribute("mc_percent");
      const auto lower = g.double_array_attribute("prior_lower");
      const auto upper = g.double_array_attribute("prior_upper");
      const std::size_t d = columns.size();
      if (units.size() != d || scales.size() != d || mc.size() != d || lower.size() != d || upper.size() != d)
        throw dem::InputError(path + ": /" + name, "its column attributes have different lengths");
      for (std::size_t k = 0; k < d; ++k)
        p.parameters.push_back({columns[k], units[k], std::isnan(mc[k]) ? std::nullopt : std::optional(mc[k]),
                                scales[k] == "log", lower[k], upper[k]});
      p.walkers = static_cast<int>(g.double_attribute("walkers"));
      p.steps = static_cast<int>(g.double_attribute("steps"));
      p.burn_in = static_cast<int>(g.double_attribute("burn_in"));
      p.thin = static_cast<int>(g.double_attribute("thin"));
      const auto u = g.open_dataset("unit_box");
      const auto v = g.open_dataset("physical");
      if (u.columns() != std::max<std::size_t>(1, d) || v.columns() != u.columns() || v.rows() != u.rows())
        throw dem::InputError(path + ": /" + name,
                              "unit_box and physical are not rows x " + std::to_string(d));
      p.rows = u.rows();
      p.unit_box = u.read<double>();
      p.physical = v.read<double>();
      out.push_back(std::move(p));
    }
    return out;
  } catch (const dem::io::Hdf5Error& e) {
    throw dem::InputError(path, std::string("not a posterior samples file: ") + e.what());
  }
}

} // namespace calidem::report
