#include "calibration/calib/posterior.hpp"

#include "calibration/calib/bayes_search.hpp"
#include "calibration/calib/calibrate.hpp"
#include "calibration/data/sample_statistics.hpp"
#include "calibration/search/ensemble_sampler.hpp"
#include "dem/random.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

namespace calidem::calib {

using nlohmann::json;

namespace {

enum Kind { flow_function = 0, bulk_density = 1, k0 = 2 };

Kind kind_of(const std::string& k) {
  return k == "flow_function" ? flow_function : k == "bulk_density" ? bulk_density : k0;
}

/// Pooled relative variance of each kind's outputs over the points evaluated with several seeds.
std::array<double, 3> packing_relative_sd(const Problem& p, const std::vector<EvaluationRecord>& recs) {
  std::array<double, 3> ss{0, 0, 0}, dof{0, 0, 0};
  std::vector<bool> grouped(recs.size(), false);
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (grouped[i] || !recs[i].ok) continue;
    std::vector<const EvaluationRecord*> g{&recs[i]};
    for (std::size_t k = i + 1; k < recs.size(); ++k)
      if (!grouped[k] && recs[k].ok && recs[k].x == recs[i].x) {
        grouped[k] = true;
        g.push_back(&recs[k]);
      }
    if (g.size() < 2) continue;
    const auto add = [&](Kind kind, const std::vector<double>& values) {
      const double m = std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
      if (!(std::abs(m) > 0)) return;
      for (const double v : values) ss[kind] += (v - m) * (v - m) / (m * m);
      dof[kind] += double(values.size()) - 1;
    };
    for (std::size_t m = 0; m < p.mcs.size(); ++m) {
      const ModelOutputs& o0 = g[0]->moisture[m].outputs;
      for (std::size_t l = 0; l < o0.sigma_u.size(); ++l) {
        std::vector<double> su, rho;
        for (const auto* r : g) {
          su.push_back(r->moisture[m].outputs.sigma_u[l]);
          rho.push_back(r->moisture[m].outputs.bulk_density[l]);
        }
        add(flow_function, su);
        add(bulk_density, rho);
      }
      if (o0.k0) {
        std::vector<double> k;
        for (const auto* r : g)
          if (r->moisture[m].outputs.k0) k.push_back(*r->moisture[m].outputs.k0);
        if (k.size() == g.size()) add(k0, k);
      }
    }
  }
  std::array<double, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = dof[k] > 0 ? std::sqrt(ss[k] / dof[k]) : 0.0;
  return out;
}

/// The posterior's misfit of one evaluation (see posterior.hpp).
double misfit_post(const Study& s, const Problem& p, const EvaluationRecord& r,
                   const std::array<double, 3>& pack) {
  const Discrepancy& disc = s.bayes.discrepancy;
  const double dk[3] = {disc.flow_function, disc.bulk_density, disc.k0};
  const double w[3] = {s.weights.flow_function, s.weights.bulk_density, s.weights.k0};
  double total = 0;
  for (std::size_t m = 0; m < p.mcs.size(); ++m)
    for (const PointResidual& point : compute_misfit(s, s.moisture[p.mcs[m]], r.moisture[m].outputs).points) {
      const PointResidual pt = point.compared(); // as the misfit compares it (the study's density measure)
      const Kind k = kind_of(pt.kind);
      const double var =
          pt.uncertainty * pt.uncertainty + std::pow(dk[k] * pt.lab, 2) + std::pow(pack[k] * pt.lab, 2);
      total += w[k] * pt.residual() * pt.residual() / var;
    }
  return total;
}

/// chi^2 quantile 0.95 for d degrees of freedom (Wilson-Hilferty).
double chi2_95(int d) {
  const double a = 2.0 / (9.0 * d);
  return d * std::pow(1 - a + 1.6448536269514722 * std::sqrt(a), 3);
}

/// emcee's integrated autocorrelation time of coordinate k: the walker-averaged normalised
/// autocorrelation function summed up to the first window M >= 5 tau(M).
double autocorrelation_time(const search::Chain& c, int burn, int k) {
  const int n = c.steps - burn;
  if (n < 4) return 0;
  std::vector<std::vector<double>> series(static_cast<std::size_t>(c.walkers));
  for (int w = 0; w < c.walkers; ++w) {
    auto& v = series[static_cast<std::size_t>(w)];
    for (int t = burn; t < c.steps; ++t) v.push_back(c.sample(t, w)(k));
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / n;
    for (auto& x : v) x -= m;
  }
  double tau = 1;
  for (int lag = 1; lag < n / 2; ++lag) {
    double f = 0;
    for (const auto& v : series) {
      double num = 0, den = 0;
      for (int t = 0; t < n; ++t) den += v[static_cast<std::size_t>(t)] * v[static_cast<std::size_t>(t)];
      for (int t = 0; t + lag < n; ++t)
        num += v[static_cast<std::size_t>(t)] * v[static_cast<std::size_t>(t + lag)];
      f += den > 0 ? num / den : 0;
    }
    tau += 2 * f / c.walkers;
    if (lag >= 5 * tau) break;
  }
  return tau;
}

} // namespace

json ParameterPosterior::to_json() const {
  json j = {{"parameter", parameter},
            {"unit", unit},
            {"scale", log_scale ? "log" : "linear"},
            {"mean", mean},
            {"median", median},
            {"lower_95", lower95},
            {"upper_95", upper95},
            {"prior", {{"lower", prior_lower}, {"upper", prior_upper}}},
            {"width_ratio", width_ratio},
            {"identified", identified},
            {"autocorrelation_time_steps", autocorrelation_time}};
  if (mc_percent)
    j["mc_percent"] = *mc_percent;
  else
    j["scope"] = "shared";
  return j;
}

json PredictiveBand::to_json() const {
  const double scale = kind == "flow_function" ? 1e-3 : 1.0;
  const auto scaled = [&](const std::vector<double>& v, double f) {
    json a = json::array();
    for (const double x : v) a.push_back(x * f);
    return a;
  };
  json lab_points = json::array();
  for (const auto& [st, v] : lab) lab_points.push_back({st / 1e3, v * scale});
  const std::string unit = kind == "flow_function" ? "_kPa" : kind == "bulk_density" ? "_kg_m3" : "";
  return {{"kind", kind},
          {"mc_percent", mc_percent},
          {kind == "k0" ? "vertical_stress_kPa" : "sigma_1_kPa", scaled(stress, 1e-3)},
          {"lower_2_5" + unit, scaled(lower, scale)},
          {"median" + unit, scaled(median, scale)},
          {"upper_97_5" + unit, scaled(upper, scale)},
          {"lab" + unit, lab_points}};
}

json Posterior::to_json() const {
  json ps = json::array();
  for (const auto& p : parameters) ps.push_back(p.to_json());
  json corr = json::array();
  for (Eigen::Index i = 0; i < correlation.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index k = 0; k < correlation.cols(); ++k) row.push_back(correlation(i, k));
    corr.push_back(row);
  }
  json bands = json::array();
  for (const auto& b : predictive) bands.push_back(b.to_json());
  double tau = 0;
  for (const auto& p : parameters) tau = std::max(tau, p.autocorrelation_time);
  return {
      {"parameters", ps},
      {"correlation", corr},
      {"correlation_of", "the scaled coordinates (log of log-scaled parameters), in the order of parameters"},
      {"sampler",
       {{"method", "affine-invariant ensemble (stretch move)"},
        {"walkers", walkers},
        {"steps", steps},
        {"burn_in", burn},
        {"thin", thin},
        {"samples", samples},
        {"samples_file", report::posterior_samples_file_name},
        {"acceptance_fraction", acceptance_fraction},
        {"max_autocorrelation_time_steps", tau}}},
      {"likelihood",
       "log p = log prior - misfit_post / 2; sigma^2 = u_lab^2 + (discrepancy lab)^2 + (packing lab)^2"},
      {"prior", "uniform in the unit box: uniform in linear, log-uniform in log-scaled parameters"},
      {"surrogate", "Gaussian process on log(misfit_post) of every successful evaluation; the sampler "
                    "uses exp(mean), the surrogate's median, not its variance"},
      {"evaluations_used", evaluations_used},
      {"packing_relative_sd",
       {{"flow_function", packing_relative_sd[0]},
        {"bulk_density", packing_relative_sd[1]},
        {"k0", packing_relative_sd[2]}}},
      {"min_misfit_post", min_misfit},
      {"predictive_source", predictive_source},
      {"predictive", bands}};
}

report::ProblemSamples Posterior::samples_file(const std::string& problem) const {
  report::ProblemSamples out;
  out.problem = problem;
  for (const auto& p : parameters)
    out.parameters.push_back({p.parameter, p.unit, p.mc_percent, p.log_scale, p.prior_lower, p.prior_upper});
  out.rows = static_cast<std::size_t>(unit_samples.rows());
  for (Eigen::Index r = 0; r < unit_samples.rows(); ++r)
    for (Eigen::Index k = 0; k < unit_samples.cols(); ++k) {
      out.unit_box.push_back(unit_samples(r, k));
      out.physical.push_back(samples_si(r, k));
    }
  out.walkers = walkers;
  out.steps = steps;
  out.burn_in = burn;
  out.thin = thin;
  return out;
}

Posterior sample_posterior(const Study& s, const Problem& p, const std::vector<EvaluationRecord>& records,
                           const Model& model, bool evaluate_draws) {
  const int d = static_cast<int>(p.coordinates.size());
  const BayesSettings& b = s.bayes;
  Posterior post;
  const std::array<double, 3> pack = packing_relative_sd(p, records);
  for (int k = 0; k < 3; ++k) post.packing_relative_sd[k] = pack[k];
  std::vector<Observation> obs;
  std::vector<double> mpost;
  for (const auto& r : records) {
    if (!r.ok) continue;
    const double m = misfit_post(s, p, r, pack);
    obs.push_back({Eigen::Map<const Eigen::VectorXd>(r.x.data(), d), true, m, r.seed});
    mpost.push_back(m);
  }
  post.evaluations_used = static_cast<long>(obs.size());
  if (obs.size() < 2) return post;
  const LogMisfitData lm = log_misfit_data(obs);
  const search::GaussianProcess gp = fit_surrogate(b.kernel, lm.data, b.seed + 0x7057);
  // exp(mean): the surrogate's median of misfit_post. Its variance is not used: averaging the
  // likelihood over it (tried) puts the mass of a misfit in the thousands where the surrogate
  // extrapolates, far from every evaluation, instead of at the fit.
  const auto log_density = [&](const Eigen::Ref<const Eigen::VectorXd>& u) {
    if ((u.array() < 0).any() || (u.array() > 1).any()) return -std::numeric_limits<double>::infinity();
    return -0.5 * std::exp(gp.predict(u).mean);
  };
  // The walkers start in a small ball around the best evaluation (emcee's advice); the burn-in,
  // half the chain, lets them spread over the posterior.
  const std::size_t best =
      static_cast<std::size_t>(std::min_element(mpost.begin(), mpost.end()) - mpost.begin());
  post.min_misfit = mpost[best];
  post.walkers = b.posterior.walkers > 0 ? b.posterior.walkers : std::max(16, 4 * d + (4 * d) % 2);
  post.steps = b.posterior.steps;
  post.burn = post.steps / 2;
  dem::Rng rng(b.seed + 0xba11);
  Eigen::MatrixXd start(post.walkers, d);
  for (int w = 0; w < post.walkers; ++w)
    for (int k = 0; k < d; ++k)
      start(w, k) = std::clamp(obs[best].x(k) + 1e-3 * (2 * dem::uniform01(rng) - 1), 0.0, 1.0);
  search::SamplerOptions so;
  so.steps = post.steps;
  so.seed = b.seed + 0x5a3;
  const search::Chain chain = search::sample_ensemble(log_density, start, so);
  post.acceptance_fraction = chain.acceptance_fraction();
  const Eigen::MatrixXd flat = chain.flat(post.burn);
  // Thinned by whole steps (every walker of each kept step), as emcee's get_chain(thin=...):
  // successive steps are correlated, so the thinned chain summarises the posterior almost as
  // well, and the summaries below and the samples file hold the same draws.
  const int after_burn = post.steps - post.burn;
  post.thin = std::max(
      1, static_cast<int>(std::ceil(double(after_burn) * post.walkers / double(max_posterior_samples))));
  const int kept_steps = (after_burn + post.thin - 1) / post.thin;
  post.unit_samples.resize(static_cast<Eigen::Index>(kept_steps) * post.walkers, d);
  for (int t = 0; t < kept_steps; ++t)
    for (int w = 0; w < post.walkers; ++w)
      post.unit_samples.row(static_cast<Eigen::Index>(t) * post.walkers + w) =
          flat.row(static_cast<Eigen::Index>(t) * post.thin * post.walkers + w);
  const Eigen::MatrixXd& kept = post.unit_samples;
  post.samples = kept.rows();
  post.samples_si.resize(kept.rows(), d);
  // Correlation of the scaled coordinates.
  const Eigen::RowVectorXd mean = kept.colwise().mean();
  const Eigen::MatrixXd centred = kept.rowwise() - mean;
  const Eigen::MatrixXd cov =
      centred.transpose() * centred / double(std::max<Eigen::Index>(1, kept.rows() - 1));
  post.correlation = Eigen::MatrixXd::Identity(d, d);
  for (int i = 0; i < d; ++i)
    for (int k = 0; k < d; ++k)
      if (cov(i, i) > 0 && cov(k, k) > 0)
        post.correlation(i, k) = cov(i, k) / std::sqrt(cov(i, i) * cov(k, k));
  for (int i = 0; i < d; ++i) {
    const Coordinate& c = p.coordinates[static_cast<std::size_t>(i)];
    const FreeParameter& f = s.free[c.parameter];
    ParameterPosterior pp;
    pp.parameter = f.name;
    pp.unit = f.parameter->unit;
    if (c.mc) pp.mc_percent = s.moisture[*c.mc].mc_percent;
    pp.log_scale = f.log;
    for (Eigen::Index r = 0; r < kept.rows(); ++r) post.samples_si(r, i) = from_unit(f, kept(r, i));
    std::vector<double> u(kept.col(i).data(), kept.col(i).data() + kept.rows()), v;
    std::sort(u.begin(), u.end());
    for (const double x : u) v.push_back(from_unit(f, x));
    pp.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    pp.median = data::quantile_of_sorted(v, 0.5);
    pp.lower95 = data::quantile_of_sorted(v, 0.025);
    pp.upper95 = data::quantile_of_sorted(v, 0.975);
    pp.prior_lower = f.lower;
    pp.prior_upper = f.upper;
    pp.width_ratio =
        data::quantile_of_sorted(u, 0.975) - data::quantile_of_sorted(u, 0.025); // the prior is [0, 1] here
    pp.identified = pp.width_ratio < b.posterior.identified_ratio;
    pp.autocorrelation_time = autocorrelation_time(chain, post.burn, i);
    post.parameters.push_back(pp);
  }

  // Predictive bands: the outputs at posterior draws (a free model) or at the evaluated points
  // inside the 95 % likelihood-ratio region (an expensive one: nothing new is computed).
  std::vector<std::vector<ModelOutputs>> outputs(p.mcs.size()); // [mc][draw]
  if (evaluate_draws) {
    post.predictive_source = "the model at " + std::to_string(b.posterior.predictive_draws) +
                             " posterior draws, with the study's seed";
    const int n = b.posterior.predictive_draws;
    for (int i = 0; i < n; ++i) {
      const Eigen::Index row =
          static_cast<Eigen::Index>((static_cast<long>(i) * flat.rows()) / std::max(1, n));
      // One draw, copied element by element (a row of the column-major matrix is strided).
      std::vector<double> x(static_cast<std::size_t>(d));
      for (int k = 0; k < d; ++k) x[static_cast<std::size_t>(k)] = flat(row, k);
      std::vector<ModelOutputs> draw;
      try {
        for (std::size_t m = 0; m < p.mcs.size(); ++m) {
          const MoistureTarget& t = s.moisture[p.mcs[m]];
          ModelInput in{parameters_at(s, p, p.mcs[m], x), t.sigma_1, t.k0_stress, p.name + "_posterior",
                        nullptr};
          draw.push_back(model.evaluate(in, s.seed));
        }
      } catch (const dem::SimulationError&) {
        continue; // a failed draw has no outputs
      }
      for (std::size_t m = 0; m < p.mcs.size(); ++m) outputs[m].push_back(draw[m]);
    }
  } else {
    const double limit = post.min_misfit + chi2_95(d);
    post.predictive_source =
        "evaluated points with misfit_post below its minimum + chi2_95(d) = " + std::to_string(limit) +
        " (nothing computed for the bands)";
    std::size_t k = 0;
    for (const auto& r : records) {
      if (!r.ok) continue;
      if (mpost[k++] <= limit)
        for (std::size_t m = 0; m < p.mcs.size(); ++m) outputs[m].push_back(r.moisture[m].outputs);
    }
  }
  for (std::size_t m = 0; m < p.mcs.size(); ++m) {
    if (outputs[m].empty()) continue;
    const MoistureTarget& t = s.moisture[p.mcs[m]];
    const auto band = [&](const std::string& kind, const std::vector<double>& stresses, auto value) {
      PredictiveBand pb;
      pb.kind = kind;
      pb.mc_percent = t.mc_percent;
      pb.stress = stresses;
      for (std::size_t l = 0; l < stresses.size(); ++l) {
        std::vector<double> v;
        for (const auto& o : outputs[m]) v.push_back(value(o, l));
        std::sort(v.begin(), v.end());
        pb.lower.push_back(data::quantile_of_sorted(v, 0.025));
        pb.median.push_back(data::quantile_of_sorted(v, 0.5));
        pb.upper.push_back(data::quantile_of_sorted(v, 0.975));
      }
      return pb;
    };
    PredictiveBand ff =
        band("flow_function", t.sigma_1, [](const ModelOutputs& o, std::size_t l) { return o.sigma_u[l]; });
    for (const auto& pt : t.flow_function) ff.lab.emplace_back(pt.sigma_1, pt.sigma_u);
    post.predictive.push_back(ff);
    if (s.measurements.bulk_density) {
      PredictiveBand bd = band("bulk_density", t.sigma_1,
                               [](const ModelOutputs& o, std::size_t l) { return o.bulk_density[l]; });
      for (const auto& pt : bulk_density_in_range(t)) bd.lab.emplace_back(pt.sigma_1, pt.density);
      post.predictive.push_back(bd);
    }
    if (s.measurements.k0 && t.k0 && outputs[m].front().k0) {
      PredictiveBand kb =
          band("k0", {t.k0_stress}, [](const ModelOutputs& o, std::size_t) { return o.k0.value_or(0); });
      kb.lab.emplace_back(t.k0->vertical_stress, t.k0->k0);
      post.predictive.push_back(kb);
    }
  }
  return post;
}

} // namespace calidem::calib
