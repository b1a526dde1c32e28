#include "calibration/report/case_files.hpp"

#include "calibration/lab/ept.hpp"
#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/hdf5_file.hpp"

#include <filesystem>

namespace calidem::report {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Moves one curve object (columns of numbers, reference_height_m) into the dataset `name` of
/// the file (rows x columns, its column names an attribute) and leaves the reference in its place.
void move_curve(json& curve, dem::io::Hdf5Group& root, const std::string& name, const std::string& where) {
  if (!curve.is_object()) throw dem::InputError(where, "is not a curve object");
  json ref = {{"hdf5", curves_file_name}, {"dataset", "/" + name}};
  std::vector<std::vector<double>> columns;
  std::string names;
  for (const auto& [key, value] : curve.items()) {
    if (value.is_array()) {
      columns.push_back(value.get<std::vector<double>>());
      names += (names.empty() ? "" : ",") + key;
      if (columns.back().size() != columns.front().size())
        throw dem::InputError(where + "." + key,
                              "has another length than " + names.substr(0, names.find(',')));
    } else if (value.is_number()) {
      ref[key] = value;
    } else {
      throw dem::InputError(where + "." + key, "is neither a column of numbers nor a number");
    }
  }
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  std::vector<double> table;
  table.reserve(rows * columns.size());
  for (std::size_t i = 0; i < rows; ++i)
    for (const auto& c : columns) table.push_back(c[i]);
  auto d = root.write_float32_compressed(name, table, std::max<std::size_t>(1, columns.size()));
  d.set_attribute("columns", names);
  ref["columns"] = names;
  curve = ref;
}

} // namespace

void write_case_files(const std::string& case_folder, const std::string& dir) {
  const std::string from = lab::output::summary_path(case_folder);
  json summary = lab::output::read_json(from);
  fs::create_directories(dir);
  const std::string to_curves = (fs::path(dir) / curves_file_name).string();
  const std::string to_summary = (fs::path(dir) / "summary.json").string();
  auto& loading = summary.at("fill_and_loading").at("loading");
  if (loading.contains("hdf5")) { // a report's case folder: already split
    const std::string curves = dem::io::read_file((fs::path(case_folder) / curves_file_name).string());
    if (fs::weakly_canonical(case_folder) == fs::weakly_canonical(dir)) return;
    dem::io::write_file_atomically(to_curves, curves);
    lab::output::write_json(to_summary, summary);
    return;
  }
  dem::io::Hdf5File f = dem::io::Hdf5File::create_in_memory(to_curves);
  dem::io::Hdf5Group root = f.root();
  root.set_attribute("format", "calidem-ept-curves");
  root.set_attribute("format_version", 1.0);
  root.set_attribute("units", "time s, height m, strain 1, stresses kPa, K 1 (float32)");
  move_curve(loading, root, "loading", from + ": fill_and_loading.loading");
  auto& levels = summary.at("levels");
  for (std::size_t k = 0; k < levels.size(); ++k)
    for (const char* phase : {"unloading", "crushing"})
      move_curve(levels[k].at(phase), root, "level_" + std::to_string(k) + "_" + phase,
                 from + ": levels[" + std::to_string(k) + "]." + phase);
  dem::io::write_file_atomically(to_curves, f.image());
  lab::output::write_json(to_summary, summary);
}

} // namespace calidem::report
