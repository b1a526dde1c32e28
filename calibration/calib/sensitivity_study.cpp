#include "calibration/calib/sensitivity_study.hpp"

#include "calibration/calib/calibrate.hpp"
#include "calibration/calib/concurrent.hpp"
#include "calibration/lab/provenance.hpp"
#include "dem/input_error.hpp"
#include "dem/io/sha256.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <set>

namespace calidem::calib {

using dem::InputError;
using nlohmann::json;

namespace {
int int_in(const json& j, const std::string& at, int lo, int hi) {
  if (!j.is_number_integer() || j.get<long>() < lo || j.get<long>() > hi)
    throw InputError(at, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return j.get<int>();
}
std::uint64_t seed_of(const json& j, const std::string& at) {
  if (!j.is_number_unsigned()) throw InputError(at, "must be a non-negative integer");
  return j.get<std::uint64_t>();
}
} // namespace

SensitivityStudy parse_sensitivity_study(const json& j, const std::string& file) {
  static const std::set<std::string> allowed{
      "comment",    "name",  "model",       "fidelity",      "test_spec", "standin", "threads", "seed",
      "parameters", "fixed", "sigma_1_kPa", "k0_stress_kPa", "outputs",   "morris",  "lhs"};
  if (!j.is_object()) throw InputError(file, "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!allowed.count(it.key())) throw InputError(file + "." + it.key(), "unknown key");
  SensitivityStudy s;
  s.file = file;
  s.source = j;
  if (!j.contains("name") || !j["name"].is_string())
    throw InputError(file + ".name", "missing required string");
  s.name = j["name"].get<std::string>();
  s.model = j.value("model", std::string("standin"));
  if (s.model != "standin" && s.model != "lab")
    throw InputError(file + ".model", "must be \"standin\" or \"lab\"");
  s.fidelity = j.value("fidelity", std::string("reduced"));
  if (s.fidelity != "full" && s.fidelity != "reduced")
    throw InputError(file + ".fidelity", "must be \"full\" or \"reduced\"");
  if (j.contains("test_spec")) s.test_spec = j["test_spec"];
  if (j.contains("standin")) {
    const json& st = j["standin"];
    if (!st.is_object()) throw InputError(file + ".standin", "must be a JSON object");
    for (auto it = st.begin(); it != st.end(); ++it)
      if (it.key() != "noise_relative" && it.key() != "delay_s")
        throw InputError(file + ".standin." + it.key(), "unknown key (allowed: noise_relative, delay_s)");
    s.standin_noise = st.value("noise_relative", 0.0);
    if (st.contains("delay_s")) {
      const json& d = st["delay_s"];
      if (!d.is_number() || !(d.get<double>() >= 0 && d.get<double>() <= 3600))
        throw InputError(file + ".standin.delay_s", "must be a number of seconds in [0, 3600]");
      s.standin_delay_s = d.get<double>();
    }
  }
  if (j.contains("threads")) s.threads = int_in(j["threads"], file + ".threads", 0, 4096);
  if (j.contains("seed")) s.seed = seed_of(j["seed"], file + ".seed");
  if (!j.contains("parameters")) throw InputError(file + ".parameters", "missing required field");
  s.parameters = parse_free_parameters(j["parameters"], file + ".parameters");
  const FixedValues fixed = parse_fixed(j.value("fixed", json::object()), file + ".fixed", s.parameters);
  s.fixed = fixed.contact;
  s.fixed_derived = fixed.derived;
  if (!j.contains("sigma_1_kPa") || !j["sigma_1_kPa"].is_array() || j["sigma_1_kPa"].empty())
    throw InputError(file + ".sigma_1_kPa", "missing: a non-empty array of consolidation stresses in kPa");
  for (std::size_t i = 0; i < j["sigma_1_kPa"].size(); ++i) {
    const auto& v = j["sigma_1_kPa"][i];
    const std::string at = file + ".sigma_1_kPa[" + std::to_string(i) + "]";
    if (!v.is_number() || !(v.get<double>() > 0)) throw InputError(at, "must be a stress > 0 kPa");
    if (!s.sigma_1.empty() && v.get<double>() * 1e3 <= s.sigma_1.back())
      throw InputError(at, "stresses must increase");
    s.sigma_1.push_back(v.get<double>() * 1e3);
  }
  if (j.contains("k0_stress_kPa")) {
    if (!j["k0_stress_kPa"].is_number() || !(j["k0_stress_kPa"].get<double>() > 0))
      throw InputError(file + ".k0_stress_kPa", "must be a stress > 0 kPa");
    s.k0_stress = j["k0_stress_kPa"].get<double>() * 1e3;
  }
  if (j.contains("outputs")) {
    s.sigma_u = s.bulk_density = s.k0 = false;
    for (std::size_t i = 0; i < j["outputs"].size(); ++i) {
      const std::string v = j["outputs"][i].is_string() ? j["outputs"][i].get<std::string>() : "";
      if (v == "sigma_u")
        s.sigma_u = true;
      else if (v == "bulk_density")
        s.bulk_density = true;
      else if (v == "k0")
        s.k0 = true;
      else
        throw InputError(file + ".outputs[" + std::to_string(i) + "]",
                         "unknown output \"" + v + "\" (allowed: sigma_u, bulk_density, k0)");
    }
  }
  if (j.contains("morris")) {
    const json& m = j["morris"];
    MorrisSettings ms;
    for (auto it = m.begin(); it != m.end(); ++it)
      if (it.key() != "trajectories" && it.key() != "levels" && it.key() != "seed")
        throw InputError(file + ".morris." + it.key(), "unknown key (allowed: trajectories, levels, seed)");
    if (m.contains("trajectories"))
      ms.trajectories = int_in(m["trajectories"], file + ".morris.trajectories", 2, 10000);
    if (m.contains("levels")) ms.levels = int_in(m["levels"], file + ".morris.levels", 2, 100);
    if (ms.levels % 2) throw InputError(file + ".morris.levels", "must be even");
    if (m.contains("seed")) ms.seed = seed_of(m["seed"], file + ".morris.seed");
    s.morris = ms;
  }
  if (j.contains("lhs")) {
    const json& m = j["lhs"];
    LhsSettings ls;
    for (auto it = m.begin(); it != m.end(); ++it)
      if (it.key() != "samples" && it.key() != "seed")
        throw InputError(file + ".lhs." + it.key(), "unknown key (allowed: samples, seed)");
    if (m.contains("samples")) ls.samples = int_in(m["samples"], file + ".lhs.samples", 3, 1000000);
    if (m.contains("seed")) ls.seed = seed_of(m["seed"], file + ".lhs.seed");
    s.lhs = ls;
  }
  if (!s.morris && !s.lhs) throw InputError(file, "needs a \"morris\" or an \"lhs\" block (or both)");
  return s;
}

json run_sensitivity(const SensitivityStudy& s, const Model& model, int cores, bool progress,
                     const PoolShape& pool) {
  std::vector<std::string> names;
  const auto label = [](double s1) {
    char b[48];
    std::snprintf(b, sizeof b, "@%gkPa", s1 / 1e3);
    return std::string(b);
  };
  if (s.sigma_u)
    for (const double s1 : s.sigma_1) names.push_back("sigma_u_kPa" + label(s1));
  if (s.bulk_density)
    for (const double s1 : s.sigma_1) names.push_back("bulk_density_kg_m3" + label(s1));
  if (s.k0) names.push_back("k0" + label(s.k0_stress));
  // Failed design points, with the outputs they lack; the statistics leave those out.
  json failures = json::array();
  std::mutex failures_mutex;
  const auto f = [&](const std::vector<double>& u, std::size_t index) {
    std::vector<Setting> values;
    for (std::size_t i = 0; i < s.parameters.size(); ++i)
      values.push_back({s.parameters[i].parameter, from_unit(s.parameters[i], u[i])});
    values.insert(values.end(), s.fixed_derived.begin(), s.fixed_derived.end());
    const ModelInput in{with_values(s.fixed, values), s.sigma_1, s.k0_stress,
                        s.name + "_" + std::to_string(index)};
    ModelOutputs out;
    std::string failure;
    try {
      out = model.evaluate(in, s.seed);
    } catch (const EvaluationFailed& e) {
      out = e.partial;
      failure = e.what();
    }
    std::vector<double> y;
    if (s.sigma_u)
      for (const double v : out.sigma_u) y.push_back(v / 1e3);
    if (s.bulk_density)
      for (const double v : out.bulk_density) y.push_back(v);
    if (s.k0) y.push_back(out.k0.value_or(std::nan("")));
    if (y.size() != names.size())
      throw std::runtime_error("sensitivity: the model returned the wrong number of outputs");
    if (!failure.empty()) {
      json missing = json::array();
      for (std::size_t o = 0; o < y.size(); ++o)
        if (!std::isfinite(y[o])) missing.push_back(names[o]);
      const std::lock_guard<std::mutex> lock(failures_mutex);
      failures.push_back(
          {{"point", index}, {"label", in.label}, {"error", failure}, {"outputs_missing", missing}});
      if (progress)
        std::printf("  %s: failed, %zu of %zu outputs missing: %s\n", in.label.c_str(), missing.size(),
                    y.size(), failure.c_str());
    }
    return y;
  };
  const EvaluationSlots slots = evaluation_slots(cores, s.threads, pool);
  std::size_t evaluated = 0; // labels the points of successive designs
  Concurrency used{1, 1};
  const BatchFunction batch = [&](const std::vector<std::vector<double>>& points) {
    std::vector<std::vector<double>> y(points.size());
    used = plan_concurrency(points.size(), slots.cores, slots.threads_per_evaluation, slots.may_overlap);
    std::atomic<std::size_t> finished{0};
    run_concurrently(points.size(), used, [&](std::size_t i) {
      const auto t0 = std::chrono::steady_clock::now();
      y[i] = f(points[i], evaluated + i);
      if (progress)
        std::printf("  %s_%zu: done, %zu of %zu points of this design  [%.1f s]\n", s.name.c_str(),
                    evaluated + i, ++finished, points.size(),
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    });
    evaluated += points.size();
    return y;
  };
  json params = json::array();
  for (const auto& p : s.parameters)
    params.push_back(
        {{"name", p.name}, {"lower", p.lower}, {"upper", p.upper}, {"scale", p.log ? "log" : "linear"}});
  json report = {{"format", "calidem-sensitivity-report"},
                 {"format_version", 1},
                 {"study", s.name},
                 {"study_file", {{"path", s.file}, {"sha256", dem::io::sha256_file(s.file)}}},
                 {"model", model.name()},
                 {"provenance", lab::provenance()},
                 {"parameters", params},
                 {"outputs", names},
                 {"note",
                  "effects are per whole bound range (unit box of the scaled parameters), in output units; "
                  "an output a failed design point lacks (see failures) is left out of the effects and "
                  "correlations that need it (Morris: effects counts the elementary effects used; LHS: "
                  "samples_used)"}};
  if (s.morris) {
    const MorrisResult m = morris(batch, s.parameters.size(), *s.morris);
    json per = json::object();
    for (std::size_t o = 0; o < names.size(); ++o) {
      json e = json::object();
      for (std::size_t p = 0; p < s.parameters.size(); ++p)
        e[s.parameters[p].name] = {{"mu", m.mu[o][p]},
                                   {"mu_star", m.mu_star[o][p]},
                                   {"sigma", m.sigma[o][p]},
                                   {"effects", m.effects_used[o][p]}};
      per[names[o]] = e;
    }
    report["morris"] = {{"trajectories", s.morris->trajectories},
                        {"levels", s.morris->levels},
                        {"seed", s.morris->seed},
                        {"evaluations", m.evaluations},
                        {"effects", per}};
  }
  if (s.lhs) {
    const LhsResult l = latin_hypercube(batch, s.parameters.size(), *s.lhs);
    json per = json::object(), samples_used = json::object();
    for (std::size_t o = 0; o < names.size(); ++o) {
      json e = json::object();
      for (std::size_t p = 0; p < s.parameters.size(); ++p) e[s.parameters[p].name] = l.spearman[o][p];
      per[names[o]] = e;
      samples_used[names[o]] = l.samples_used[o];
    }
    report["lhs"] = {{"samples", s.lhs->samples},    {"seed", s.lhs->seed}, {"spearman", per},
                     {"samples_used", samples_used}, {"x_unit_box", l.x},   {"y", l.y}};
  }
  // In point order, whatever order the workers finished them in.
  std::sort(failures.begin(), failures.end(), [](const json& a, const json& b) {
    return a.at("point").get<std::size_t>() < b.at("point").get<std::size_t>();
  });
  report["failures"] = failures;
  report["concurrency"] = {{"points_at_once", used.workers}, {"dem_threads_each", used.dem_threads}};
  if (pool.workers > 0)
    report["concurrency"]["pool"] = {{"workers", pool.workers},
                                     {"threads_per_worker", pool.threads_per_worker}};
  return report;
}

} // namespace calidem::calib
