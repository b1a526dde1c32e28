#include "calibration/calib/status.hpp"

#include "calibration/calib/history.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/lab/ept.hpp"
#include "dem/input_error.hpp"
#include "dem/io/text_file.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>

namespace calidem::calib {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// Seconds since the newest file directly in `dir` (or its checkpoints/) was written. The run may
/// replace its checkpoint meanwhile: a file gone since the listing is skipped.
double seconds_since_written(const fs::path& dir) {
  std::optional<fs::file_time_type> newest;
  for (const fs::path& d : {dir, dir / "checkpoints"}) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const auto t = e.last_write_time(ec);
      if (!ec && e.is_regular_file(ec) && (!newest || t > *newest)) newest = t;
    }
  }
  if (!newest) return 0;
  return std::chrono::duration<double>(fs::file_time_type::clock::now() - *newest).count();
}

json runs_status(const fs::path& evaluations) {
  json unfinished = json::array(), failed = json::array();
  long finished = 0;
  double finished_wall = 0; // s, the finished runs' own compute time (summary cost; no waiting)
  if (fs::is_directory(evaluations))
    for (const auto& e : fs::directory_iterator(evaluations)) {
      // eval_X.damaged-N: a folder moved aside (lab_test_model.cpp), no longer a run.
      if (!e.is_directory() || e.path().filename().string().find(".damaged-") != std::string::npos) continue;
      const fs::path dir = e.path();
      if (lab::ept_finished(dir.string())) {
        ++finished;
        const json summary = dem::io::read_json_file(lab::output::summary_path(dir.string()));
        if (summary.contains("cost")) finished_wall += summary["cost"].value("wall_s", 0.0);
        continue;
      }
      json run = {{"folder", dir.filename().string()}};
      const fs::path config = dir / "config.json";
      if (fs::exists(config)) {
        const json c = dem::io::read_json_file(config.string());
        const json& spec = c.contains("spec") ? c["spec"] : c;
        run["name"] = spec.value("name", std::string());
        if (spec.contains("sigma_1_kPa")) run["levels"] = spec["sigma_1_kPa"].size();
      }
      run["levels_done"] = lab::ept_levels_written(dir.string());
      if (const auto failure = lab::ept_failure(dir.string())) { // final: it is not rerun
        run["error"] = failure->error;
        failed.push_back(run);
        continue;
      }
      std::string checkpoint;
      std::error_code ec;
      for (const auto& c : fs::directory_iterator(dir / "checkpoints", ec))
        if (checkpoint.empty() || c.path().filename().string() > checkpoint)
          checkpoint = c.path().filename().string();
      run["checkpoint"] = checkpoint.empty() ? json() : json(checkpoint);
      run["seconds_since_written"] = seconds_since_written(dir);
      unfinished.push_back(run);
    }
  const auto by_folder = [](const json& a, const json& b) { return a["folder"] < b["folder"]; };
  std::sort(unfinished.begin(), unfinished.end(), by_folder);
  std::sort(failed.begin(), failed.end(), by_folder);
  return {
      {"folder", evaluations.string()},
      {"finished", finished},
      {"mean_wall_s_finished", finished > 0 ? json(finished_wall / static_cast<double>(finished)) : json()},
      {"failed", failed},
      {"unfinished", unfinished}};
}

/// The runs part of a status, as text (nothing for a model without run folders).
std::string format_runs(const json& st) {
  std::string out;
  char b[512];
  if (st.contains("runs")) {
    const json& runs = st["runs"];
    std::snprintf(b, sizeof b, "EPT runs in %s: %ld finished, %zu failed, %zu unfinished\n",
                  runs["folder"].get<std::string>().c_str(), runs["finished"].get<long>(),
                  runs["failed"].size(), runs["unfinished"].size());
    out += b;
    if (!runs["mean_wall_s_finished"].is_null()) {
      std::snprintf(b, sizeof b, "  a finished run computed for %.1f min of wall time on average\n",
                    runs["mean_wall_s_finished"].get<double>() / 60);
      out += b;
    }
    for (const auto& r : runs["failed"]) {
      const std::string levels = r.contains("levels") ? std::to_string(r["levels"].get<long>()) : "?";
      out += "  " + r["folder"].get<std::string>() + " " + r.value("name", std::string()) +
             ": failed after " + std::to_string(r["levels_done"].get<long>()) + " of " + levels +
             " levels: " + r["error"].get<std::string>() + "\n";
    }
    for (const auto& r : runs["unfinished"]) {
      const std::string levels = r.contains("levels") ? std::to_string(r["levels"].get<long>()) : "?";
      std::snprintf(b, sizeof b, "  %s %s: %ld of %s levels, checkpoint %s, last written %.0f s ago\n",
                    r["folder"].get<std::string>().c_str(), r.value("name", std::string()).c_str(),
                    r["levels_done"].get<long>(), levels.c_str(),
                    r["checkpoint"].is_null() ? "none" : r["checkpoint"].get<std::string>().c_str(),
                    r["seconds_since_written"].get<double>());
      out += b;
    }
  }
  return out;
}

} // namespace

json calibration_status(const Study& s, const std::string& runs_dir) {
  const std::string history = (fs::path(runs_dir) / "history.h5").string();
  const bool exists = fs::exists(history);
  const auto records =
      exists ? read_history(history)
             : std::map<std::string, std::vector<EvaluationRecord>>{}; // a rename: never half-written
  const bool bayes = s.search_method == "bayes";
  const int global_budget = bayes || s.global.algorithm == "none" ? 0 : s.global.max_evaluations;
  // After a global stage, the local stage's first point is the best one so far again: a row,
  // read back, not counted (calibrate.cpp). Without one, the start is a new point and counted.
  const int local_budget =
      bayes || s.local.algorithm == "none" ? 0 : s.local.max_evaluations + (global_budget > 0 ? 1 : 0);
  const int bayes_budget = bayes ? s.bayes.max_evaluations : 0; // its design, rounds and replicate seeds
  const int replicate_budget = s.replicates - 1;
  json problems = json::array();
  long recorded = 0, planned = 0;
  for (const Problem& p : make_problems(s)) {
    const auto it = records.find(p.name);
    const std::vector<EvaluationRecord> none;
    const auto& r = it == records.end() ? none : it->second;
    long by_stage[5] = {0, 0, 0, 0, 0}, failed = 0; // by Stage code
    std::optional<std::size_t> best;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const int code = static_cast<int>(r[i].stage);
      if (code >= 0 && code < 5) ++by_stage[code];
      if (!r[i].ok) {
        ++failed;
        continue;
      }
      // As calibrate.cpp's fitted point: the study's seed (a Bayesian search's replicate seeds are not).
      if (r[i].stage != Stage::replicate && r[i].seed == s.seed && (!best || r[i].misfit < r[*best].misfit))
        best = i;
    }
    json pj = {{"name", p.name},
               {"evaluations", r.size()},
               {"failed", failed},
               {"global", {{"recorded", by_stage[0]}, {"at_most", global_budget}}},
               {"local", {{"recorded", by_stage[1]}, {"at_most", local_budget}}},
               {"replicate", {{"recorded", by_stage[2]}, {"at_most", replicate_budget}}},
               {"last_stage", r.empty() ? json() : json(to_string(r.back().stage))}};
    if (bayes) pj["bayes"] = {{"recorded", by_stage[3] + by_stage[4]}, {"at_most", bayes_budget}};
    if (best)
      pj["best"] = {{"index", *best},
                    {"misfit", r[*best].misfit},
                    {"terms",
                     {{"flow_function", r[*best].terms.flow_function},
                      {"bulk_density", r[*best].terms.bulk_density},
                      {"k0", r[*best].terms.k0}}},
                    {"point", describe_point(s, p, r[*best].x)}};
    recorded += static_cast<long>(r.size());
    planned += global_budget + local_budget + bayes_budget + replicate_budget;
    problems.push_back(pj);
  }
  json out = {{"format", "calidem-calibration-status"},
              {"format_version", 1},
              {"study", s.name},
              {"study_file", s.file},
              {"history", history},
              {"history_exists", exists},
              {"evaluations",
               {{"recorded", recorded},
                {"planned_at_most", planned},
                {"left_at_most", std::max(0L, planned - recorded)}}},
              {"problems", problems}};
  if (s.model == "lab") out["runs"] = runs_status(fs::path(runs_dir) / "evaluations");
  return out;
}

json sensitivity_status(const SensitivityStudy& s, const std::string& runs_dir) {
  const long k = static_cast<long>(s.parameters.size());
  const long morris = s.morris ? s.morris->trajectories * (k + 1) : 0, lhs = s.lhs ? s.lhs->samples : 0;
  json out = {{"format", "calidem-sensitivity-status"},
              {"format_version", 1},
              {"study", s.name},
              {"study_file", s.file},
              {"design_points", {{"morris", morris}, {"lhs", lhs}, {"total", morris + lhs}}}};
  if (s.model == "lab") out["runs"] = runs_status(fs::path(runs_dir) / "evaluations");
  return out;
}

std::string format_status(const json& st) {
  std::string out;
  char b[512];
  if (st["format"] == "calidem-sensitivity-status") {
    const json& d = st["design_points"];
    std::snprintf(b, sizeof b, "sensitivity %s (%s): %ld design points (Morris %ld, LHS %ld)\n",
                  st["study"].get<std::string>().c_str(), st["study_file"].get<std::string>().c_str(),
                  d["total"].get<long>(), d["morris"].get<long>(), d["lhs"].get<long>());
    return b + format_runs(st);
  }
  std::snprintf(b, sizeof b, "calibration %s (%s): history %s%s\n", st["study"].get<std::string>().c_str(),
                st["study_file"].get<std::string>().c_str(), st["history"].get<std::string>().c_str(),
                st["history_exists"].get<bool>() ? "" : " (none yet)");
  out += b;
  std::snprintf(b, sizeof b, "  %-10s %11s %9s %9s %10s %6s  %-11s %s\n", "problem", "evaluations", "global",
                "local", "replicates", "failed", "best misfit", "at");
  out += b;
  const auto stage = [](const json& j) {
    return std::to_string(j["recorded"].get<long>()) + "/" + std::to_string(j["at_most"].get<long>());
  };
  for (const auto& p : st["problems"]) {
    const bool has_best = p.contains("best");
    char misfit[32] = "-";
    if (has_best) std::snprintf(misfit, sizeof misfit, "%.4g", p["best"]["misfit"].get<double>());
    std::snprintf(b, sizeof b, "  %-10s %11ld %9s %9s %10s %6ld  %-11s %s\n",
                  p["name"].get<std::string>().c_str(), p["evaluations"].get<long>(),
                  stage(p["global"]).c_str(), stage(p["local"]).c_str(), stage(p["replicate"]).c_str(),
                  p["failed"].get<long>(), misfit,
                  has_best ? p["best"]["point"].get<std::string>().c_str() : "");
    out += b;
  }
  for (const auto& p : st["problems"])
    if (p.contains("bayes")) {
      std::snprintf(b, sizeof b, "  %s: Bayesian search %s (design, rounds and replicate seeds)\n",
                    p["name"].get<std::string>().c_str(), stage(p["bayes"]).c_str());
      out += b;
    }
  const json& ev = st["evaluations"];
  std::snprintf(
      b, sizeof b,
      "  %ld evaluations recorded of at most %ld, so at most %ld left (stages may end early on their "
      "tolerances)\n",
      ev["recorded"].get<long>(), ev["planned_at_most"].get<long>(), ev["left_at_most"].get<long>());
  out += b;
  return out + format_runs(st);
}

} // namespace calidem::calib
