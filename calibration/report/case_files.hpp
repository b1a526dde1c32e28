#pragma once
// A finished case of a lab-test study as its report keeps it: the run's summary.json without
// its curves, and the curves (loading, and each level's unloading and crushing) in curves.h5 as
// float32, compressed. The report folder then holds every number the report cites and the
// figures draw, at a tenth of the summary's size as JSON text; the curves are for figures,
// never for computing on, so float32 (7 digits) loses nothing a figure shows.
#include <string>

#include <nlohmann/json.hpp>

namespace calidem::report {

/// Writes dir/summary.json and dir/curves.h5 from the run folder `case_folder`: from its
/// summary.json with curves, or, for a folder a report wrote (curves already in curves.h5),
/// copies both. IoError or InputError naming the file on failure.
void write_case_files(const std::string& case_folder, const std::string& dir);

/// Where the curve objects of a summary are replaced by references into curves.h5: each
/// becomes {"hdf5": "curves.h5", "dataset": "/loading" (or "/level_K_unloading", "/level_K_crushing"),
/// "columns": "time_s,height_m,...", "reference_height_m": ...}: a rows x columns float32 dataset.
inline constexpr const char* curves_file_name = "curves.h5";

} // namespace calidem::report
