#pragma once
// Import of points digitised with WebPlotDigitizer (WPD), the usual way lab data published only as
// figures gets into a lab data file. WPD writes two CSV layouts:
//
//  - one dataset ("View Data" > Download .CSV): rows "x,y", no header; with a locale whose decimal
//    mark is a comma, WPD separates columns with ';' and writes decimal commas ("17,9; 2,0");
//  - all datasets ("Export all data"): a first line of dataset names, each followed by one empty
//    cell ("KPRS 1%,,KPRS 2%,"), a second line of axis names ("X,Y,X,Y"), then rows holding the
//    i-th point of every dataset side by side, with empty cells where a dataset has fewer points.
//
// A single line of column labels above the numbers ("sigma_1,sigma_u") is also accepted. Values
// are in the figure's axis units; for a flow function x = sigma_1 and y = sigma_u, both in kPa.
#include "calibration/data/lab_data.hpp"

#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::data {

struct WpdPoint {
  double x = 0;
  double y = 0;
  std::size_t line = 0; // 1-based line of the CSV it came from, for messages
};

struct WpdDataset {
  std::string name;             // from the names line; "dataset N" (1-based) when the file has none
  std::vector<WpdPoint> points; // in file order
};

/// Reads every dataset of a WPD CSV. Malformed lines throw dem::InputError("file.csv:LINE", ...).
std::vector<WpdDataset> read_wpd_csv(const std::string& path);

/// A flow function read from a WPD CSV.
struct WpdFlowFunction {
  std::string file;                      // the CSV it came from
  std::string dataset;                   // the WPD dataset name
  double mc_percent = 0;                 // percent, dry basis (given by the user: WPD does not know it)
  double uncertainty = 0;                // Pa, reading uncertainty given for every point
  std::vector<FlowFunctionPoint> points; // SI, sorted by sigma_1, uncertainty origin "reading"
  std::vector<WpdPoint> figure;          // the same points in the figure's units (kPa), same order
};

/// Reads one dataset of a WPD CSV as a flow function (x = sigma_1 in kPa, y = sigma_u in kPa) and
/// sorts it by sigma_1. `dataset` names the WPD dataset; it may be empty when the file holds one.
/// Every point must satisfy the lab data rules (stresses in (0, 1e5) kPa, sigma_u < sigma_1, no
/// sigma_1 twice); a violation names the CSV line.
WpdFlowFunction import_wpd_flow_function(const std::string& path, double moisture_percent,
                                         double uncertainty_kPa, const std::string& dataset = "");

/// Adds `ff` as a new flow-function curve to a lab data file's JSON: into the moisture entry with
/// exactly ff.mc_percent, or a new entry placed in moisture order. The result is validated as a
/// whole (messages name `file`). A curve with the same reference at that moisture content is an
/// error: importing the same figure twice would count its points twice.
nlohmann::ordered_json merge_flow_function(const nlohmann::ordered_json& dataset, const WpdFlowFunction& ff,
                                           const std::string& reference, const std::string& file);

/// What to import where: `calidem import-wpd DATASET.json FLOW.csv --mc PERCENT --uncertainty KPA
/// [--dataset NAME] [--reference TEXT] [--output FILE]` (calibration/cli/import_wpd.cpp).
struct WpdImportRequest {
  std::string lab_data;       // the lab data file (JSON) merged into
  std::string csv;            // the WPD CSV
  double mc_percent = 0;      // percent, dry basis
  double uncertainty_kPa = 0; // reading uncertainty of every point
  std::string dataset;        // the WPD dataset; may be empty when the CSV holds one
  std::string reference;      // empty: "WebPlotDigitizer: FLOW.csv, dataset 'NAME'"
  std::string output;         // empty: lab_data itself
};

struct WpdImportResult {
  std::string output;    // the file written
  std::string reference; // the curve's reference
  std::size_t points = 0;
};

/// Merges a WPD flow function into a lab data file (in place unless `output` is given; the file
/// is replaced only once the merged data validate, and a lab data file that is already wrong is
/// not merged into). Bad input throws dem::InputError.
WpdImportResult import_wpd(const WpdImportRequest& request);

} // namespace calidem::data
