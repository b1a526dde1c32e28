#pragma once
// How a study splits into search problems: one joint problem when any free parameter is shared
// across moisture contents, else one problem per moisture content (named mc_<MC>). A problem's
// search vector holds its shared coordinates first, then each moisture content's own.
#include "calibration/calib/parameters.hpp"
#include "calibration/calib/study.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace calidem::calib {

/// One coordinate of a problem's search vector: a free parameter, for one moisture content or
/// (shared) for all of the problem's.
struct Coordinate {
  std::size_t parameter;         // index in study.free
  std::optional<std::size_t> mc; // index in study.moisture; nullopt: shared
};

struct Problem {
  std::string name;
  std::vector<std::size_t> mcs; // indices in study.moisture
  std::vector<Coordinate> coordinates;
};

/// "mc_2" for 2 %: the name of a moisture content's problem and history group.
std::string mc_name(double mc_percent);

std::vector<Problem> make_problems(const Study& study);

/// The contact parameters of moisture content `mc` (index in study.moisture) at the unit-box
/// point x of problem p: the fixed ones, then the free ones (k1 before lambda_p, which sets k2).
lab::ContactSpec parameters_at(const Study& study, const Problem& p, std::size_t mc,
                               const std::vector<double>& x);

/// The point's free parameters in SI ("surface_energy 21, ..."), for progress lines.
std::string describe_point(const Study& study, const Problem& p, const std::vector<double>& x);

} // namespace calidem::calib
