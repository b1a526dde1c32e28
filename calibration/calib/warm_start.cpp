#include "calibration/calib/warm_start.hpp"

#include "calibration/calib/calibrate.hpp"
#include "dem/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace calidem::calib {

using nlohmann::json;

namespace {

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)});
}

/// Why the other study's problem cannot give data to this one (empty: it can).
std::string study_mismatch(const Study& s, const Problem& p, const json& other) {
  for (const char* k : {"model", "fidelity", "test_spec", "standin", "lab_data"})
    if (other.value(k, json()) != s.source.value(k, json())) return std::string("another ") + k;
  if (!other.contains("moisture") || !other["moisture"].is_array()) return "no moisture list";
  const json& om = other["moisture"];
  std::vector<const json*> mine;
  for (const std::size_t m : p.mcs) mine.push_back(&s.source["moisture"][m]);
  if (p.name == "joint" && om.size() != mine.size()) return "other moisture contents";
  for (const json* e : mine) {
    bool found = false;
    for (const auto& o : om)
      if (o.value("mc_percent", json()) == e->value("mc_percent", json()) &&
          o.value("k0_stress_kPa", json()) == e->value("k0_stress_kPa", json()))
        found = true;
    if (!found) return "other moisture contents";
  }
  return "";
}

} // namespace

json WarmStartFile::to_json() const {
  return {{"path", path}, {"used", used}, {"failed_used", failed_used}, {"rejected", rejected}};
}

json WarmStart::to_json() const {
  json f = json::array();
  for (const auto& x : files) f.push_back(x.to_json());
  return {{"evaluations", records.size()}, {"files", f}};
}

WarmStart load_warm_start(const Study& s, const Problem& p, const std::string& own_history) {
  WarmStart out;
  for (const std::string& path : s.bayes.warm_start) {
    WarmStartFile file{path, 0, 0, {}};
    std::error_code ec;
    if (std::filesystem::exists(own_history, ec) && std::filesystem::equivalent(path, own_history, ec))
      throw dem::InputError(s.file + ".search.bayes.warm_start",
                            path + " is this calibration's own history (it is replayed, not a warm start)");
    const HistoryFile h = read_history_file(path);
    json other;
    try {
      other = json::parse(h.study_json);
    } catch (const json::exception&) {
      throw dem::InputError(path, "the history's stored study is not JSON");
    }
    const auto it = h.records.find(p.name);
    const std::string why = it == h.records.end() ? "no problem " + p.name : study_mismatch(s, p, other);
    if (!why.empty()) {
      long n = 0;
      for (const auto& [name, recs] : h.records) n += static_cast<long>(recs.size());
      file.rejected[why] += n;
      out.files.push_back(file);
      continue;
    }
    for (const EvaluationRecord& r : it->second) {
      if (r.moisture.size() != p.mcs.size()) {
        ++file.rejected["other moisture contents"];
        continue;
      }
      EvaluationRecord w = r;
      w.x.assign(p.coordinates.size(), 0.0);
      bool inside = true;
      for (std::size_t i = 0; i < p.coordinates.size(); ++i) {
        const Coordinate& c = p.coordinates[i];
        std::size_t k = 0;
        if (c.mc)
          while (p.mcs[k] != *c.mc) ++k;
        const FreeParameter& f = s.free[c.parameter];
        const double v = f.parameter->get(r.moisture[k].parameters);
        const double u = to_unit(f, v);
        if (!(u >= -1e-12 && u <= 1 + 1e-12)) inside = false;
        w.x[i] = std::clamp(u, 0.0, 1.0);
      }
      if (!inside) {
        ++file.rejected["outside this study's box"];
        continue;
      }
      bool same = true;
      for (std::size_t k = 0; k < p.mcs.size() && same; ++k) {
        const lab::ContactSpec want = parameters_at(s, p, p.mcs[k], w.x);
        for (const auto& par : parameters())
          same = same && close(par.get(want), par.get(r.moisture[k].parameters));
      }
      if (!same) {
        ++file.rejected["other fixed parameters"];
        continue;
      }
      if (r.ok) {
        try {
          w.terms = {};
          for (std::size_t k = 0; k < p.mcs.size(); ++k) {
            w.moisture[k].terms = compute_misfit(s, s.moisture[p.mcs[k]], r.moisture[k].outputs).terms;
            w.terms.flow_function += w.moisture[k].terms.flow_function;
            w.terms.bulk_density += w.moisture[k].terms.bulk_density;
            w.terms.k0 += w.moisture[k].terms.k0;
          }
          w.misfit = w.terms.total();
        } catch (const std::runtime_error&) {
          ++file.rejected["outputs of another shape"];
          continue;
        }
      } else {
        ++file.failed_used;
      }
      ++file.used;
      out.records.push_back(std::move(w));
    }
    out.files.push_back(file);
  }
  return out;
}

} // namespace calidem::calib
