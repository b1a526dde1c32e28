#pragma once
// The stages both virtual tests are built from, following the seed paper (sections 2.2, 2.3,
// 4.2): rainfall fill and rest, confined loading by the top platen to a target stress,
// confined unloading until the platen is free, mould removal and relaxation, and unconfined
// compression past the peak. Each appends what it measured to a Curve.
#include "calibration/lab/cell.hpp"
#include "calibration/lab/stage.hpp"

#include <vector>

#include <nlohmann/json.hpp>

namespace calidem::lab {

/// Stresses (Pa) averaged over one sample interval, at its end.
struct CurvePoint {
  double time;     // s
  double platen_z; // m, sample height
  double top, bottom, lateral;
};
using Curve = std::vector<CurvePoint>;

/// Columns time_s, height_m, strain (against `reference_height`), top_kPa, bottom_kPa,
/// lateral_kPa, and K = lateral / mean vertical.
nlohmann::json curve_to_json(const Curve& c, double reference_height);
Curve curve_from_json(const nlohmann::json& j);

/// Fill by rainfall, rest until the kinetic energy is low and the coordination number steady,
/// then put the top platen on the packing.
std::vector<StageLog> fill_and_rest(Cell& cell, const TestSpec& spec, StageRunner& runner);

/// What the cell showed at the end of a confined loading stage.
struct ConfinedState {
  double top_stress, bottom_stress, lateral_stress; // Pa, averaged over the trigger interval
  double height;                                    // m
  double bulk_density;                              // kg/m^3, mass / (area height)
  double lateral_ratio() const { return lateral_stress / (0.5 * (top_stress + bottom_stress)); }
  nlohmann::json to_json() const;
};

/// Moves the top platen down at the consolidation speed until its stress reaches `target`.
StageLog confined_load(Cell& cell, const TestSpec& spec, StageRunner& runner, double target, Curve& curve,
                       ConfinedState& reached, const std::string& stage = "consolidation");

/// Moves it up at the same speed until it carries no load, then stops it.
StageLog confined_unload(Cell& cell, const TestSpec& spec, StageRunner& runner, Curve& curve);

/// Removes the mould and lets the sample relax until at rest (or relax_max_time).
StageLog remove_mould_and_relax(Cell& cell, const TestSpec& spec, StageRunner& runner);

struct CrushResult {
  double peak_stress = 0;  // Pa, sigma_u
  double peak_strain = 0;  // 1
  double start_height = 0; // m
  std::string ended;
};

/// Unconfined compression at the crush speed until the stress has fallen to post_peak_fraction
/// of its peak (and the strain passed the peak by post_peak_strain), or, with plateau_strain
/// set, until the peak has held for that much strain, or max_crush_strain.
StageLog crush(Cell& cell, const TestSpec& spec, StageRunner& runner, Curve& curve, CrushResult& result);

} // namespace calidem::lab
