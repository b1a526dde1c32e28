#include "calibration/calib/ept_runs.hpp"

#include <cstdint>
#include <set>
#include <stdexcept>
#include <tuple>

namespace calidem::calib {

namespace {

/// The fields of a run folder's key that a calibration varies (lab_test_model.cpp spec_json):
/// the study's test_spec and fidelity are the same for all of them (and for a warm start's,
/// warm_start.hpp), so they need not be part of it. Exact doubles, as the folder key's JSON is.
using RunSpec = std::tuple<std::vector<double>, double, std::vector<double>, std::uint64_t>;

void add_runs(const Study& s, const Problem& p, const std::vector<EvaluationRecord>& records,
              std::set<RunSpec>& into) {
  for (const EvaluationRecord& r : records) {
    if (r.moisture.size() != p.mcs.size())
      throw std::logic_error("count_ept_runs: a record of problem " + p.name + " holds " +
                             std::to_string(r.moisture.size()) + " moisture contents, the problem " +
                             std::to_string(p.mcs.size()));
    for (std::size_t k = 0; k < p.mcs.size(); ++k) {
      const MoistureTarget& t = s.moisture[p.mcs[k]];
      std::vector<double> contact;
      for (const auto& par : parameters())
        if (!par.derived()) contact.push_back(par.get(r.moisture[k].parameters));
      into.emplace(t.sigma_1, t.k0_stress, std::move(contact), r.seed);
    }
  }
}

} // namespace

EptRunCount count_ept_runs(const Study& s, const std::vector<ProblemEvaluations>& problems) {
  std::set<RunSpec> own, warm;
  for (const ProblemEvaluations& e : problems) {
    if (e.own) add_runs(s, *e.problem, *e.own, own);
    if (e.warm) add_runs(s, *e.problem, *e.warm, warm);
  }
  EptRunCount c;
  c.computed = static_cast<long>(own.size());
  for (const RunSpec& r : warm)
    if (!own.count(r)) ++c.reused;
  return c;
}

} // namespace calidem::calib
