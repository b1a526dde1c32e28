#include "calibration/report/calibration_report.hpp"

namespace calidem::report {

using nlohmann::json;

namespace {

json terms_json(const MisfitTerms& t) {
  return {{"flow_function", t.flow_function},
          {"bulk_density", t.bulk_density},
          {"k0", t.k0},
          {"total", t.total()}};
}

json residual_json(const PointResidual& r) {
  // Stresses in kPa as everywhere in files; densities and K0 are already in their file units.
  const double scale = r.kind == "flow_function" ? 1e-3 : 1.0;
  const std::string unit = r.kind == "flow_function" ? "_kPa" : r.kind == "bulk_density" ? "_kg_m3" : "";
  json j = {{"kind", r.kind},
            {r.kind == "k0" ? "vertical_stress_kPa" : "sigma_1_kPa", r.stress / 1e3},
            {"lab" + unit, r.lab * scale},
            {"model" + unit, r.model * scale},
            {"uncertainty" + unit, r.uncertainty * scale},
            {"residual" + unit, r.residual() * scale},
            {"normalised_residual", r.normalised_residual()}};
  if (r.kind != "bulk_density") return j;
  // The solid fractions beside the densities (issue 28): the model's always, the lab's where the
  // lab data state a solid density; "compared_as" says which measure the misfit squared.
  j["compared_as"] = r.as_solid_fraction ? "solid_fraction" : "bulk_density";
  if (const auto m = r.model_solid_fraction()) {
    j["model_particle_density_kg_m3"] = *r.model_particle_density;
    j["model_solid_fraction"] = *m;
  }
  if (const auto l = r.lab_solid_fraction()) {
    j["lab_solid_density_kg_m3"] = *r.lab_solid_density;
    j["lab_solid_fraction"] = *l;
    j["uncertainty_solid_fraction"] = r.uncertainty / *r.lab_solid_density;
    if (const auto m = r.model_solid_fraction()) j["residual_solid_fraction"] = *m - *l;
  }
  return j;
}

json file_json(const FileDigest& f) {
  return {{"path", f.path}, {"sha256", f.sha256}};
}

json problem_json(const ProblemReport& p) {
  json stages = json::array();
  for (const auto& s : p.stages)
    stages.push_back({{"stage", s.stage},
                      {"algorithm", s.algorithm},
                      {"result", s.result},
                      {"evaluations", s.evaluations}});
  json failures = json::array();
  for (const auto& f : p.failures) failures.push_back({{"evaluation", f.evaluation}, {"error", f.error}});
  json j = {{"name", p.name},
            {"moisture_mc_percent", p.moisture_mc_percent},
            {"dimension", p.dimension},
            {"stages", stages},
            {"evaluations",
             {{"total", p.evaluations},
              {"computed_this_run", p.computed_this_run},
              {"replayed_from_history", p.replayed_from_history},
              {"failed", p.failed}}},
            {"failures", failures},
            {"evaluation_wall_s", p.evaluation_wall_s}};
  for (const auto& [key, section] : p.search_sections) j[key] = section;
  if (!p.best) {
    j["fitted"] = false;
    j["note"] = "no evaluation succeeded";
    return j;
  }
  const BestEvaluation& b = *p.best;
  j["fitted"] = true;
  j["best_evaluation"] = b.index;
  j["misfit"] = b.misfit;
  j["misfit_terms"] = terms_json(b.terms);
  json xs = json::array();
  for (const auto& f : b.free_parameters) {
    json e = {{"parameter", f.parameter},
              {"unit", f.unit},
              {"value", f.value},
              {"unit_box", f.unit_box},
              {"at_bound", f.at_bound}};
    if (f.mc_percent)
      e["mc_percent"] = *f.mc_percent;
    else
      e["scope"] = "shared";
    xs.push_back(e);
  }
  j["free_parameters"] = xs;
  return j;
}

json moisture_json(const MoistureReport& m) {
  json points = json::array();
  for (const auto& r : m.residuals) points.push_back(residual_json(r));
  json parameters = json::object();
  for (const auto& [key, value] : m.parameters) parameters[key] = value;
  json sd_su = json::array();
  for (const double sd : m.replicates.sigma_u_sd) sd_su.push_back(sd / 1e3);
  json j = {{"mc_percent", m.mc_percent},
            {"problem", m.problem},
            {"parameters", parameters},
            {"misfit", m.terms.total()},
            {"misfit_terms", terms_json(m.terms)},
            {"flow_function_r2", m.flow_function_r2},
            {"residuals", points}};
  if (m.bulk_density_from_mc_percent) j["bulk_density_from_mc_percent"] = *m.bulk_density_from_mc_percent;
  if (m.k0_from_mc_percent) j["k0_from_mc_percent"] = *m.k0_from_mc_percent;
  j["replicates"] = {{"seeds", m.replicates.seeds},
                     {"misfit_of_problem", m.replicates.misfit_of_problem},
                     {"misfit_mean", m.replicates.misfit_mean},
                     {"misfit_sd", m.replicates.misfit_sd},
                     {"sigma_u_sd_kPa", sd_su},
                     {"note", "the first is the fitted evaluation (seed of the study)"}};
  return j;
}

} // namespace

json to_json(const CalibrationReport& r) {
  json data_files = json::array();
  for (const auto& f : r.data_files) data_files.push_back(file_json(f));
  json problems = json::array();
  for (const auto& p : r.problems) problems.push_back(problem_json(p));
  json moisture = json::array();
  for (const auto& m : r.moisture) moisture.push_back(moisture_json(m));
  json j = {
      {"format", "calidem-calibration-report"},
      {"format_version", 1},
      {"study", r.study},
      {"study_file", file_json(r.study_file)},
      {"data_files", data_files},
      {"model", r.model},
      {"fidelity", r.fidelity ? json(*r.fidelity) : json(nullptr)},
      {"provenance", r.provenance},
      {"cores", r.cores},
      {"concurrency",
       {{"problems_at_once", r.concurrency.problems_at_once},
        {"moisture_contents_at_once", r.concurrency.moisture_contents_at_once},
        {"dem_threads_each", r.concurrency.dem_threads_each}}},
      {"units", "stresses kPa, densities kg/m3, K0 dimensionless; parameters SI with the unit in the name"},
      {"misfit", r.misfit},
      {"misfit_terms", terms_json(r.terms)},
      {"misfit_definition", "sum over points of weight * ((model - lab) / uncertainty)^2"},
      {"evaluations", r.evaluations},
      {"evaluations_computed_this_run", r.evaluations_computed_this_run},
      {"evaluations_replayed_from_history", r.evaluations_replayed_from_history},
      {"ept_runs_computed", r.ept_runs_computed},
      {"ept_runs_reused", r.ept_runs_reused},
      {"evaluation_wall_s", r.evaluation_wall_s},
      {"wall_s_this_run", r.wall_s_this_run},
      {"history", r.history},
      {"problems", problems},
      {"moisture", moisture},
      {"study_source", r.study_source},
  };
  if (r.concurrency.pool)
    j["concurrency"]["pool"] = {{"workers", r.concurrency.pool->workers},
                                {"threads_per_worker", r.concurrency.pool->threads_per_worker}};
  if (r.command) j["command"] = *r.command;
  return j;
}

} // namespace calidem::report
