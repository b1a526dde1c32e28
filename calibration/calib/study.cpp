#include "calibration/calib/study.hpp"

#include "calibration/calib/misfit.hpp"
#include "calibration/lab/spec.hpp"
#include "dem/input_error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace calidem::calib {

using dem::format_number;
using dem::InputError;
using nlohmann::json;

namespace {

void check_keys(const json& j, const std::string& path, const std::set<std::string>& allowed) {
  if (!j.is_object()) throw InputError(path, "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (allowed.count(it.key())) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(path + "." + it.key(), "unknown key (allowed: " + list + ")");
  }
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) throw InputError(where, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(where, "must be finite");
  return v;
}

double number_in(const json& j, const std::string& where, double lo, double hi) {
  const double v = number(j, where);
  if (v < lo || v > hi)
    throw InputError(where, "must be in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                                format_number(v));
  return v;
}

/// {"flow_function", "bulk_density", "k0"}: one number per kind of data, each in [0, hi],
/// `fallback` where absent (weights, model discrepancies).
template <class PerKind>
void per_kind(const json& j, const std::string& at, double fallback, double hi, PerKind& out) {
  check_keys(j, at, {"flow_function", "bulk_density", "k0"});
  out.flow_function = number_in(j.value("flow_function", json(fallback)), at + ".flow_function", 0, hi);
  out.bulk_density = number_in(j.value("bulk_density", json(fallback)), at + ".bulk_density", 0, hi);
  out.k0 = number_in(j.value("k0", json(fallback)), at + ".k0", 0, hi);
}

/// A study's bound or fixed value: inside the parameter's physical range (its descriptor's).
double physical(const Parameter& p, const json& j, const std::string& where) {
  const double v = number(j, where);
  const bool low_ok = p.field.lower_open ? v > p.field.lower : v >= p.field.lower;
  const bool high_ok = p.field.upper_open ? v < p.field.upper : v <= p.field.upper;
  if (!low_ok || !high_ok)
    throw InputError(where, "value " + format_number(v) + " is outside the physical range of " + p.path +
                                ", " + dem::describe_range(p.field));
  return v;
}

int integer_in(const json& j, const std::string& where, long lo, long hi) {
  if (!j.is_number_integer()) throw InputError(where, "must be an integer");
  const long v = j.get<long>();
  if (v < lo || v > hi)
    throw InputError(where, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

std::string string_of(const json& j, const std::string& where) {
  if (!j.is_string()) throw InputError(where, "must be a string");
  return j.get<std::string>();
}

SearchStage parse_stage(const json& j, const std::string& path, bool global) {
  check_keys(j, path, {"algorithm", "max_evaluations", "xtol_rel", "ftol_rel", "ftol_abs", "initial_step"});
  SearchStage s;
  s.algorithm = string_of(j.value("algorithm", json("none")), path + ".algorithm");
  const std::set<std::string> allowed = global ? std::set<std::string>{"DIRECT_L", "CRS2", "ISRES", "none"}
                                               : std::set<std::string>{"BOBYQA", "COBYLA", "SBPLX", "none"};
  if (!allowed.count(s.algorithm)) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(path + ".algorithm",
                     "unknown algorithm \"" + s.algorithm + "\" (allowed: " + list + ")");
  }
  if (s.algorithm != "none") {
    if (!j.contains("max_evaluations"))
      throw InputError(path + ".max_evaluations", "missing required field (evaluation budget of the stage)");
    s.max_evaluations = integer_in(j["max_evaluations"], path + ".max_evaluations", 1, 1000000);
  }
  if (j.contains("xtol_rel")) s.xtol_rel = number_in(j["xtol_rel"], path + ".xtol_rel", 0, 1);
  if (j.contains("ftol_rel")) s.ftol_rel = number_in(j["ftol_rel"], path + ".ftol_rel", 0, 1);
  if (j.contains("ftol_abs")) s.ftol_abs = number_in(j["ftol_abs"], path + ".ftol_abs", 0, 1e300);
  if (j.contains("initial_step"))
    s.initial_step = number_in(j["initial_step"], path + ".initial_step", 1e-6, 1);
  return s;
}

BayesSettings parse_bayes(const json& j, const std::string& at, std::uint64_t study_seed) {
  check_keys(j, at,
             {"initial_design", "batch_size", "max_evaluations", "kernel", "acquisition", "lcb_beta",
              "max_seeds_per_point", "seed", "discrepancy", "posterior", "warm_start", "comment"});
  BayesSettings b;
  b.seed = study_seed;
  if (j.contains("initial_design"))
    b.initial_design = integer_in(j["initial_design"], at + ".initial_design", 0, 100000);
  if (j.contains("batch_size")) b.batch_size = integer_in(j["batch_size"], at + ".batch_size", 1, 1024);
  if (!j.contains("max_evaluations"))
    throw InputError(at + ".max_evaluations",
                     "missing required field (evaluations per problem: initial design, rounds and "
                     "replicate seeds)");
  b.max_evaluations = integer_in(j["max_evaluations"], at + ".max_evaluations", 1, 1000000);
  if (b.initial_design && *b.initial_design > b.max_evaluations)
    throw InputError(at + ".initial_design",
                     "must be <= max_evaluations (" + std::to_string(b.max_evaluations) + ")");
  const std::string kernel = string_of(j.value("kernel", json("matern52")), at + ".kernel");
  if (kernel == "matern52")
    b.kernel = search::Kernel::matern52;
  else if (kernel == "squared_exponential")
    b.kernel = search::Kernel::squared_exponential;
  else
    throw InputError(at + ".kernel", "must be \"matern52\" or \"squared_exponential\"");
  const std::string acq =
      string_of(j.value("acquisition", json("expected_improvement")), at + ".acquisition");
  if (acq == "expected_improvement")
    b.acquisition = Acquisition::expected_improvement;
  else if (acq == "lower_confidence_bound")
    b.acquisition = Acquisition::lower_confidence_bound;
  else
    throw InputError(at + ".acquisition", "must be \"expected_improvement\" or \"lower_confidence_bound\"");
  if (j.contains("lcb_beta")) b.lcb_beta = number_in(j["lcb_beta"], at + ".lcb_beta", 0, 100);
  if (j.contains("max_seeds_per_point"))
    b.max_seeds_per_point = integer_in(j["max_seeds_per_point"], at + ".max_seeds_per_point", 1, 100);
  if (j.contains("seed")) {
    if (!j["seed"].is_number_unsigned()) throw InputError(at + ".seed", "must be a non-negative integer");
    b.seed = j["seed"].get<std::uint64_t>();
  }
  if (j.contains("discrepancy")) {
    per_kind(j["discrepancy"], at + ".discrepancy", 0.0, 10, b.discrepancy);
  }
  if (j.contains("posterior")) {
    const std::string p = at + ".posterior";
    check_keys(j["posterior"], p, {"walkers", "steps", "identified_ratio", "predictive_draws"});
    const json& e = j["posterior"];
    if (e.contains("walkers")) {
      b.posterior.walkers = integer_in(e["walkers"], p + ".walkers", 0, 100000);
      if (b.posterior.walkers % 2) throw InputError(p + ".walkers", "must be even (0: chosen)");
    }
    if (e.contains("steps")) b.posterior.steps = integer_in(e["steps"], p + ".steps", 10, 10000000);
    if (e.contains("identified_ratio"))
      b.posterior.identified_ratio = number_in(e["identified_ratio"], p + ".identified_ratio", 0, 1);
    if (e.contains("predictive_draws"))
      b.posterior.predictive_draws = integer_in(e["predictive_draws"], p + ".predictive_draws", 0, 100000);
  }
  if (j.contains("warm_start")) {
    const json& w = j["warm_start"];
    if (!w.is_array()) throw InputError(at + ".warm_start", "must be an array of history.h5 files");
    for (std::size_t i = 0; i < w.size(); ++i)
      b.warm_start.push_back(string_of(w[i], at + ".warm_start[" + std::to_string(i) + "]"));
  }
  return b;
}

// Bulk density or K0 source MC: a number (must exist in the data) or "nearest" (the default).
std::optional<double> choose_mc(const json& entry, const std::string& key, const std::string& where,
                                const std::vector<double>& available, double mc, const std::string& what,
                                const std::string& data_file) {
  if (available.empty())
    throw InputError(where, "the lab data " + data_file + " hold no " + what + " measurement");
  const json v = entry.value(key, json("nearest"));
  if (v.is_string()) {
    if (v.get<std::string>() != "nearest")
      throw InputError(where, "must be a moisture content in percent or \"nearest\"");
    double best = available.front();
    for (const double a : available)
      if (std::abs(a - mc) < std::abs(best - mc)) best = a;
    return best;
  }
  const double want = number(v, where);
  for (const double a : available)
    if (a == want) return a;
  std::string list;
  for (const double a : available) list += (list.empty() ? "" : ", ") + format_number(a);
  throw InputError(where, "no " + what + " at MC " + format_number(want) + " % in " + data_file +
                              " (available: " + list + ")");
}

} // namespace

bool Study::joint() const {
  return std::any_of(free.begin(), free.end(), [](const FreeParameter& f) { return !f.per_moisture; });
}

std::vector<FreeParameter> parse_free_parameters(const json& j, const std::string& path) {
  if (!j.is_array() || j.empty()) throw InputError(path, "must be a non-empty array of free parameters");
  std::vector<FreeParameter> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const std::string at = path + "[" + std::to_string(i) + "]";
    const json& e = j[i];
    check_keys(e, at, {"name", "unit", "lower", "upper", "scale", "scope", "start", "comment"});
    FreeParameter f;
    if (!e.contains("name")) throw InputError(at + ".name", "missing required field");
    const std::string written = string_of(e["name"], at + ".name");
    const Parameter* info = find_parameter(written);
    if (!info) {
      std::string list;
      for (const auto& p : parameters()) list += (list.empty() ? "" : ", ") + std::string(p.name());
      throw InputError(at + ".name", "unknown parameter \"" + written + "\" (allowed: " + list +
                                         ", or their paths contact.<name>)");
    }
    f.parameter = info;
    f.name = std::string(info->name());
    for (const auto& g : out)
      if (g.name == f.name) throw InputError(at + ".name", "parameter \"" + f.name + "\" is listed twice");
    // The unit is required and must be the SI unit: a study in other units is converted, not labelled.
    if (!e.contains("unit"))
      throw InputError(at + ".unit", "missing required field (must be \"" + info->unit + "\")");
    const std::string unit = string_of(e["unit"], at + ".unit");
    if (unit != info->unit)
      throw InputError(at + ".unit",
                       "wrong unit \"" + unit + "\" for " + f.name + ": must be \"" + info->unit + "\"");
    if (!e.contains("lower")) throw InputError(at + ".lower", "missing required field");
    if (!e.contains("upper")) throw InputError(at + ".upper", "missing required field");
    f.lower = physical(*info, e["lower"], at + ".lower");
    f.upper = physical(*info, e["upper"], at + ".upper");
    if (!(f.lower < f.upper))
      throw InputError(at + ".upper", "bounds reversed or empty: lower " + format_number(f.lower) +
                                          " must be < upper " + format_number(f.upper));
    const std::string scale = string_of(e.value("scale", json("linear")), at + ".scale");
    if (scale != "linear" && scale != "log") throw InputError(at + ".scale", "must be \"linear\" or \"log\"");
    f.log = scale == "log";
    if (f.log && !(f.lower > 0)) throw InputError(at + ".lower", "must be > 0 with \"scale\": \"log\"");
    const std::string scope = string_of(
        e.value("scope", json(info->per_moisture_by_default ? "per_moisture" : "shared")), at + ".scope");
    if (scope != "shared" && scope != "per_moisture")
      throw InputError(at + ".scope", "must be \"shared\" or \"per_moisture\"");
    f.per_moisture = scope == "per_moisture";
    if (e.contains("start")) f.start = number_in(e["start"], at + ".start", f.lower, f.upper);
    out.push_back(f);
  }
  const auto has = [&](std::string_view n) {
    return std::any_of(out.begin(), out.end(), [&](const FreeParameter& f) { return f.name == n; });
  };
  for (const auto& p : parameters())
    if (p.derived() && has(p.name()) && has(p.sets))
      throw InputError(path, std::string(p.sets) + " and " + std::string(p.name()) +
                                 " cannot both be free (one sets the other)");
  return out;
}

FixedValues parse_fixed(const json& j, const std::string& path, const std::vector<FreeParameter>& free) {
  if (!j.is_object()) throw InputError(path, "must be an object {parameter: value in SI}");
  std::vector<Setting> values;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = path + "." + it.key();
    const Parameter* info = find_parameter(it.key());
    if (!info) throw InputError(at, "unknown parameter");
    for (const auto& f : free)
      if (f.parameter == info) throw InputError(at, "parameter is both fixed and free");
    for (const auto& v : values)
      if (v.parameter == info) throw InputError(at, "parameter is fixed twice (by its name and its path)");
    values.push_back({info, physical(*info, it.value(), at)});
  }
  const auto has = [&](std::string_view n) {
    return std::any_of(values.begin(), values.end(),
                       [&](const Setting& v) { return v.parameter->name() == n; });
  };
  for (const auto& p : parameters())
    if (p.derived() && has(p.name()) && has(p.sets))
      throw InputError(path, std::string(p.sets) + " and " + std::string(p.name()) +
                                 " cannot both be fixed (one sets the other)");
  FixedValues out{with_values(lab::ContactSpec{}, values), {}};
  for (const auto& v : values)
    if (v.parameter->derived()) out.derived.push_back(v);
  if (has("k1") || has("k2") || has("lambda_p")) {
    const bool free_stiffness = std::any_of(free.begin(), free.end(), [](const FreeParameter& f) {
      return f.name == "k1" || f.name == "k2" || f.name == "lambda_p";
    });
    if (!free_stiffness && out.contact.k2 < out.contact.k1) throw InputError(path + ".k2", "must be >= k1");
  }
  return out;
}

Study parse_study(const json& j, const std::string& file) {
  check_keys(j, file,
             {"comment", "name", "model", "fidelity", "test_spec", "standin", "lab_data", "measurements",
              "moisture", "parameters", "fixed", "weights", "uncertainty", "density_measure", "seed",
              "replicates", "search", "threads"});
  Study s;
  s.file = file;
  s.source = j;
  if (!j.contains("name"))
    throw InputError(file + ".name", "missing required field (names runs/ and reports/ folders)");
  s.name = string_of(j["name"], file + ".name");
  if (s.name.empty() || s.name.find_first_of("/\\ ") != std::string::npos)
    throw InputError(file + ".name", "must be a non-empty name without '/', '\\' or spaces");
  s.model = string_of(j.value("model", json("standin")), file + ".model");
  if (s.model != "standin" && s.model != "lab")
    throw InputError(file + ".model", "must be \"standin\" (analytic stand-in) or \"lab\" (virtual EPT)");
  s.fidelity = string_of(j.value("fidelity", json("reduced")), file + ".fidelity");
  if (s.fidelity != "full" && s.fidelity != "reduced")
    throw InputError(file + ".fidelity", "must be \"full\" or \"reduced\"");
  if (j.contains("test_spec")) {
    if (!j["test_spec"].is_object()) throw InputError(file + ".test_spec", "must be an object");
    for (const char* k : {"contact", "sigma_1_kPa", "k0_stress_kPa", "seed", "fidelity", "cases", "name"})
      if (j["test_spec"].contains(k))
        throw InputError(file + ".test_spec." + k,
                         "set by the calibration (parameters, data, seed, fidelity)");
    s.test_spec = j["test_spec"];
  }
  {
    // The model's particle density, as the virtual tests would use it (the fidelity preset and
    // the test_spec; the stand-in has no particles and takes the same, Table 2's by default).
    json spec = s.test_spec;
    spec["fidelity"] = s.fidelity;
    s.model_particle_density = lab::parse_test_spec(spec, file + ".test_spec").particles.density;
  }
  if (j.contains("standin")) {
    check_keys(j["standin"], file + ".standin", {"noise_relative", "delay_s"});
    s.standin_noise =
        number_in(j["standin"].value("noise_relative", json(0.0)), file + ".standin.noise_relative", 0, 0.5);
    s.standin_delay_s =
        number_in(j["standin"].value("delay_s", json(0.0)), file + ".standin.delay_s", 0, 3600);
  }
  if (j.contains("seed")) {
    if (!j["seed"].is_number_unsigned()) throw InputError(file + ".seed", "must be a non-negative integer");
    s.seed = j["seed"].get<std::uint64_t>();
  }
  if (j.contains("replicates")) s.replicates = integer_in(j["replicates"], file + ".replicates", 1, 100);
  if (j.contains("threads")) s.threads = integer_in(j["threads"], file + ".threads", 0, 4096);

  if (j.contains("measurements")) {
    const json& m = j["measurements"];
    if (!m.is_array() || m.empty()) throw InputError(file + ".measurements", "must be a non-empty array");
    s.measurements = {false, false, false};
    for (std::size_t i = 0; i < m.size(); ++i) {
      const std::string v = string_of(m[i], file + ".measurements[" + std::to_string(i) + "]");
      if (v == "flow_function")
        s.measurements.flow_function = true;
      else if (v == "bulk_density")
        s.measurements.bulk_density = true;
      else if (v == "k0")
        s.measurements.k0 = true;
      else
        throw InputError(file + ".measurements[" + std::to_string(i) + "]",
                         "unknown measurement \"" + v + "\" (allowed: flow_function, bulk_density, k0)");
    }
  }
  if (!s.measurements.flow_function)
    throw InputError(file + ".measurements",
                     "must include flow_function (it sets the consolidation stresses)");
  if (j.contains("weights")) {
    per_kind(j["weights"], file + ".weights", 1.0, 1e6, s.weights);
  }
  if (j.contains("uncertainty")) {
    const std::string at = file + ".uncertainty";
    check_keys(j["uncertainty"], at, {"source", "default_relative"});
    const std::string src = string_of(j["uncertainty"].value("source", json("data")), at + ".source");
    if (src != "data" && src != "relative")
      throw InputError(at + ".source", "must be \"data\" or \"relative\"");
    s.uncertainty_from_data = src == "data";
    s.default_relative_uncertainty =
        number_in(j["uncertainty"].value("default_relative", json(0.05)), at + ".default_relative", 1e-6, 10);
  }

  if (j.contains("density_measure")) {
    const std::string at = file + ".density_measure";
    const std::string v = string_of(j["density_measure"], at);
    if (v == "bulk_density")
      s.density_measure = DensityMeasure::bulk_density;
    else if (v == "solid_fraction")
      s.density_measure = DensityMeasure::solid_fraction;
    else
      throw InputError(at,
                       "must be \"bulk_density\" (kg/m3, the default) or \"solid_fraction\" (bulk density "
                       "over each side's particle density), got \"" +
                           v + "\"");
    if (s.density_measure == DensityMeasure::solid_fraction && !s.measurements.bulk_density)
      throw InputError(at, "\"solid_fraction\" compares bulk densities, but bulk_density is not among the "
                           "measurements");
  }

  if (!j.contains("parameters"))
    throw InputError(file + ".parameters", "missing required field (the free parameters)");
  s.free = parse_free_parameters(j["parameters"], file + ".parameters");
  const FixedValues fixed = parse_fixed(j.value("fixed", json::object()), file + ".fixed", s.free);
  s.fixed = fixed.contact;
  s.fixed_derived = fixed.derived;

  if (!j.contains("search")) throw InputError(file + ".search", "missing required field");
  {
    const std::string at = file + ".search";
    check_keys(j["search"], at, {"method", "global", "local", "bayes", "failure_penalty"});
    s.search_method = string_of(j["search"].value("method", json("nlopt")), at + ".method");
    if (s.search_method != "nlopt" && s.search_method != "bayes")
      throw InputError(at + ".method", "must be \"nlopt\" (global and local stages) or \"bayes\"");
    if (s.search_method == "bayes") {
      for (const char* k : {"global", "local"})
        if (j["search"].contains(k))
          throw InputError(at + "." + k, "an NLopt stage; the \"bayes\" method takes \"bayes\" settings");
      if (!j["search"].contains("bayes"))
        throw InputError(at + ".bayes", "missing required field (the Bayesian search's settings)");
      s.bayes = parse_bayes(j["search"]["bayes"], at + ".bayes", s.seed);
    } else {
      if (j["search"].contains("bayes")) throw InputError(at + ".bayes", "only with \"method\": \"bayes\"");
      if (j["search"].contains("global")) s.global = parse_stage(j["search"]["global"], at + ".global", true);
      if (j["search"].contains("local")) s.local = parse_stage(j["search"]["local"], at + ".local", false);
      if (s.global.algorithm == "none" && s.local.algorithm == "none")
        throw InputError(at, "needs a global or a local stage (or both)");
    }
    if (j["search"].contains("failure_penalty"))
      s.failure_penalty = number_in(j["search"]["failure_penalty"], at + ".failure_penalty", 0, 1e300);
  }

  // The data and the moisture contents fitted.
  if (!j.contains("lab_data"))
    throw InputError(file + ".lab_data", "missing required field (a file in experiments_data/)");
  s.lab_data_file = string_of(j["lab_data"], file + ".lab_data");
  s.lab_data = data::load_lab_data(s.lab_data_file);
  if (s.density_measure == DensityMeasure::solid_fraction && !s.lab_data.densities.solid)
    throw InputError(file + ".density_measure",
                     "\"solid_fraction\" needs the lab material's solid density, and " + s.lab_data_file +
                         " has no solid_density_kg_m3 (add it with its solid_density_reference, or compare "
                         "\"bulk_density\")");
  if (!j.contains("moisture")) throw InputError(file + ".moisture", "missing required field");
  const json& ms = j["moisture"];
  if (!ms.is_array() || ms.empty()) throw InputError(file + ".moisture", "must be a non-empty array");
  std::vector<double> bd_mcs, k0_mcs;
  for (const auto& m : s.lab_data.moisture) {
    if (m.bulk_density) bd_mcs.push_back(m.mc_percent);
    if (m.k0) k0_mcs.push_back(m.mc_percent);
  }
  const auto entry_at = [&](double mc) -> const data::MoistureData& {
    for (const auto& m : s.lab_data.moisture)
      if (m.mc_percent == mc) return m;
    throw std::logic_error("moisture content vanished");
  };
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const std::string at = file + ".moisture[" + std::to_string(i) + "]";
    const json& e = ms[i];
    check_keys(
        e, at,
        {"mc_percent", "bulk_density_mc_percent", "k0_mc_percent", "k0_stress_kPa", "start", "comment"});
    if (!e.contains("mc_percent")) throw InputError(at + ".mc_percent", "missing required field");
    MoistureTarget t;
    t.mc_percent = number_in(e["mc_percent"], at + ".mc_percent", 0, 100);
    for (const auto& o : s.moisture)
      if (o.mc_percent == t.mc_percent) throw InputError(at + ".mc_percent", "moisture content listed twice");
    const data::MoistureData* ff = nullptr;
    std::string ff_list;
    for (const auto& m : s.lab_data.moisture) {
      if (m.flow_function.empty()) continue;
      ff_list += (ff_list.empty() ? "" : ", ") + format_number(m.mc_percent);
      if (m.mc_percent == t.mc_percent) ff = &m;
    }
    if (!ff)
      throw InputError(at + ".mc_percent", "no flow function at MC " + format_number(t.mc_percent) +
                                               " % in " + s.lab_data_file + " (available: " + ff_list + ")");
    for (const auto& c : ff->flow_function)
      for (const auto& p : c.points) t.flow_function.push_back(p);
    std::stable_sort(t.flow_function.begin(), t.flow_function.end(),
                     [](const auto& a, const auto& b) { return a.sigma_1 < b.sigma_1; });
    for (const auto& p : t.flow_function)
      if (t.sigma_1.empty() || t.sigma_1.back() != p.sigma_1) t.sigma_1.push_back(p.sigma_1);
    if (s.measurements.bulk_density) {
      t.bulk_density_mc = choose_mc(e, "bulk_density_mc_percent", at + ".bulk_density_mc_percent", bd_mcs,
                                    t.mc_percent, "bulk density", s.lab_data_file);
      t.bulk_density = entry_at(*t.bulk_density_mc).bulk_density->points;
    } else if (e.contains("bulk_density_mc_percent")) {
      throw InputError(at + ".bulk_density_mc_percent", "bulk_density is not among the measurements");
    }
    if (s.measurements.bulk_density && bulk_density_in_range(t).empty())
      throw InputError(at + ".bulk_density_mc_percent",
                       "no bulk density point of MC " + format_number(*t.bulk_density_mc) +
                           " % lies within the flow function's sigma_1 range");
    if (s.measurements.k0) {
      t.k0_mc =
          choose_mc(e, "k0_mc_percent", at + ".k0_mc_percent", k0_mcs, t.mc_percent, "K0", s.lab_data_file);
      t.k0 = entry_at(*t.k0_mc).k0;
      t.k0_stress = entry_at(*t.k0_mc).k0->vertical_stress;
    } else if (e.contains("k0_mc_percent")) {
      throw InputError(at + ".k0_mc_percent", "k0 is not among the measurements");
    }
    if (e.contains("k0_stress_kPa"))
      t.k0_stress = 1e3 * number_in(e["k0_stress_kPa"], at + ".k0_stress_kPa", 1e-3, 1e6);
    if (s.model == "lab" && s.measurements.k0 && t.k0_stress >= t.sigma_1.back())
      throw InputError(at + ".k0_stress_kPa", "the K0 stress must lie below the largest sigma_1 (" +
                                                  format_number(t.sigma_1.back() / 1e3) +
                                                  " kPa): the virtual EPT reads K on its loading path");
    if (e.contains("start")) {
      // Per-moisture starts: a local search from a known fit (one per moisture content).
      const json& st = e["start"];
      if (!st.is_object()) throw InputError(at + ".start", "must be an object {parameter: value in SI}");
      for (const auto& [name, value] : st.items()) {
        const std::string where = at + ".start." + name;
        const Parameter* named = find_parameter(name);
        std::size_t k = 0;
        while (k < s.free.size() && s.free[k].parameter != named) ++k;
        if (k == s.free.size() || !s.free[k].per_moisture)
          throw InputError(where, "not a free per-moisture parameter of this study");
        t.start[k] = number_in(value, where, s.free[k].lower, s.free[k].upper);
      }
    }
    s.moisture.push_back(std::move(t));
  }
  return s;
}

Study load_study(const std::string& file) {
  return parse_study(read_json_file(file), file);
}

} // namespace calidem::calib
