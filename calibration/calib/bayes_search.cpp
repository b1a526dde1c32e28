#include "calibration/calib/bayes_search.hpp"

#include "dem/random.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <stdexcept>

#include <nlopt.hpp>

namespace calidem::calib {

using nlohmann::json;

namespace {

/// Offset that keeps log(misfit) finite for a perfect fit.
constexpr double log_floor = 1e-12;

bool same_point(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a - b).cwiseAbs().maxCoeff() <= 1e-12;
}

/// P(feasible | x): a kernel-weighted success fraction of the evaluations (Nadaraya-Watson with
/// a tenth of a pseudo-observation at the overall success rate, so that far from every
/// evaluation it is that rate, and next to a failure it is below a tenth of it). Length scales: the
/// surrogate's, clipped to [0.05, 0.3] of the unit box, so that a smooth misfit does not blur a sharp failure
/// boundary over the box. Without any failure it is 1.
class Feasibility {
public:
  Feasibility(const std::vector<Observation>& obs, const Eigen::VectorXd& length_scales)
      : obs_(obs), ls_(length_scales.cwiseMax(0.05).cwiseMin(0.3)) {
    long ok = 0;
    for (const auto& o : obs) ok += o.ok ? 1 : 0;
    any_failed_ = ok < static_cast<long>(obs.size());
    rate_ = obs.empty() ? 1.0 : double(ok) / double(obs.size());
  }
  double operator()(const Eigen::VectorXd& x) const {
    if (!any_failed_) return 1.0;
    double w_ok = prior_weight * rate_, w_all = prior_weight;
    for (const auto& o : obs_) {
      const double w = std::exp(-0.5 * search::scaled_distance2(o.x, x, ls_));
      w_all += w;
      if (o.ok) w_ok += w;
    }
    return w_ok / w_all;
  }

private:
  static constexpr double prior_weight = 0.1;
  const std::vector<Observation>& obs_;
  Eigen::VectorXd ls_;
  bool any_failed_ = false;
  double rate_ = 1;
};

double normal_pdf(double z) {
  return std::exp(-0.5 * z * z) / std::sqrt(2 * std::numbers::pi);
}
double normal_cdf(double z) {
  return 0.5 * std::erfc(-z / std::sqrt(2.0));
}

/// The improvement the acquisition expects at x over the incumbent f_best (log misfit), >= 0.
double acquisition(const BayesSettings& b, const search::GaussianProcess& gp, const Eigen::VectorXd& x,
                   double f_best) {
  const search::Prediction p = gp.predict(x);
  const double s = std::sqrt(p.variance);
  if (b.acquisition == Acquisition::lower_confidence_bound)
    return std::max(0.0, f_best - (p.mean - b.lcb_beta * s));
  const double d = f_best - p.mean;
  if (!(s > 1e-12)) return std::max(0.0, d);
  const double z = d / s;
  return std::max(0.0, d * normal_cdf(z) + s * normal_pdf(z));
}

struct Maximum {
  Eigen::VectorXd x;
  double value = -std::numeric_limits<double>::infinity();
};

/// argmax of f over the unit box: DIRECT_L (deterministic) for the global pass, then BOBYQA
/// polishes from its best point and from each of `starts`; the best wins, the first on a tie.
template <class F> Maximum maximise(F&& f, int d, const std::vector<Eigen::VectorXd>& starts) {
  struct Ctx {
    F* f;
    int d;
  } ctx{&f, d};
  const auto objective = [](unsigned, const double* xs, double*, void* data) -> double {
    auto* c = static_cast<Ctx*>(data);
    return (*c->f)(Eigen::Map<const Eigen::VectorXd>(xs, c->d));
  };
  Maximum best;
  const auto consider = [&](const std::vector<double>& x) {
    const Eigen::VectorXd v = Eigen::Map<const Eigen::VectorXd>(x.data(), d);
    const double y = f(v);
    if (y > best.value) best = {v, y};
  };
  const auto run = [&](nlopt::algorithm alg, std::vector<double> x, int maxeval) {
    nlopt::opt opt(alg, static_cast<unsigned>(d));
    opt.set_lower_bounds(std::vector<double>(d, 0.0));
    opt.set_upper_bounds(std::vector<double>(d, 1.0));
    opt.set_maxeval(maxeval);
    if (alg == nlopt::LN_BOBYQA) {
      opt.set_initial_step(0.05);
      opt.set_xtol_rel(1e-6);
    }
    opt.set_max_objective(objective, &ctx);
    double y = 0;
    try {
      opt.optimize(x, y);
    } catch (const nlopt::roundoff_limited&) {
      // the point reached is still a candidate
    }
    consider(x);
  };
  run(nlopt::GN_DIRECT_L, std::vector<double>(d, 0.5), 120 * d);
  std::vector<Eigen::VectorXd> polish{best.x};
  polish.insert(polish.end(), starts.begin(), starts.end());
  for (const auto& s : polish) {
    std::vector<double> x(s.data(), s.data() + d);
    for (auto& v : x) v = std::clamp(v, 0.0, 1.0);
    run(nlopt::LN_BOBYQA, x, 40 * d);
  }
  return best;
}

std::vector<Observation> observations_of(const std::vector<EvaluationRecord>& records) {
  std::vector<Observation> out;
  for (const auto& r : records)
    out.push_back({Eigen::Map<const Eigen::VectorXd>(r.x.data(), static_cast<Eigen::Index>(r.x.size())), r.ok,
                   r.misfit, r.seed});
  return out;
}

} // namespace

LogMisfitData log_misfit_data(const std::vector<Observation>& obs) {
  std::vector<const Observation*> ok;
  for (const auto& o : obs)
    if (o.ok) ok.push_back(&o);
  LogMisfitData out;
  if (ok.empty()) return out;
  const auto d = ok.front()->x.size();
  // Replicates: the observations at one point (any seeds); pooled over the points with several.
  std::vector<bool> grouped(ok.size(), false);
  double ss = 0;
  long dof = 0;
  for (std::size_t i = 0; i < ok.size(); ++i) {
    if (grouped[i]) continue;
    std::vector<double> v{std::log(ok[i]->misfit + log_floor)};
    for (std::size_t k = i + 1; k < ok.size(); ++k)
      if (!grouped[k] && same_point(ok[i]->x, ok[k]->x)) {
        grouped[k] = true;
        v.push_back(std::log(ok[k]->misfit + log_floor));
      }
    if (v.size() < 2) continue;
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    for (const double y : v) ss += (y - m) * (y - m);
    dof += static_cast<long>(v.size()) - 1;
    ++out.replicated_points;
  }
  out.pooled_variance = dof > 0 ? ss / double(dof) : 0.0;
  out.data.x.resize(static_cast<Eigen::Index>(ok.size()), d);
  out.data.y.resize(static_cast<Eigen::Index>(ok.size()));
  for (std::size_t i = 0; i < ok.size(); ++i) {
    out.data.x.row(static_cast<Eigen::Index>(i)) = ok[i]->x.transpose();
    out.data.y(static_cast<Eigen::Index>(i)) = std::log(ok[i]->misfit + log_floor);
  }
  out.data.noise_variance =
      Eigen::VectorXd::Constant(static_cast<Eigen::Index>(ok.size()), out.pooled_variance);
  return out;
}

search::GaussianProcess fit_surrogate(search::Kernel kernel, const search::TrainingData& data,
                                      std::uint64_t seed) {
  search::FitOptions o;
  o.restarts = 2;
  o.max_evaluations = 200;
  o.seed = seed;
  return search::fit(kernel, data, o);
}

std::vector<std::vector<double>> latin_hypercube(int n, int d, std::uint64_t seed) {
  dem::Rng rng(seed);
  std::vector<std::vector<double>> x(static_cast<std::size_t>(n),
                                     std::vector<double>(static_cast<std::size_t>(d)));
  for (int k = 0; k < d; ++k) {
    std::vector<int> perm(static_cast<std::size_t>(n));
    std::iota(perm.begin(), perm.end(), 0);
    // Fisher-Yates with dem::uniform01 (std::shuffle differs between library vendors).
    for (int i = n - 1; i > 0; --i)
      std::swap(perm[static_cast<std::size_t>(i)],
                perm[static_cast<std::size_t>(std::min(i, static_cast<int>(dem::uniform01(rng) * (i + 1))))]);
    for (int i = 0; i < n; ++i)
      x[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)] =
          (perm[static_cast<std::size_t>(i)] + dem::uniform01(rng)) / n;
  }
  return x;
}

json BayesRound::to_json() const {
  return {{"evaluations_before", evaluations_before},
          {"proposed", proposed},
          {"replicate", replicate},
          {"incumbent_log_misfit", incumbent_log_misfit},
          {"noise_sd_log_misfit", noise_sd},
          {"best_acquisition", best_acquisition}};
}

json BayesSearchResult::to_json() const {
  json r = json::array();
  for (const auto& x : rounds) r.push_back(x.to_json());
  return {
      {"initial_design", initial_design}, {"warm_start_evaluations", warm_start_evaluations}, {"rounds", r}};
}

BayesSearchResult run_bayes_search(const Study& s, const Problem& p, BatchEvaluator& ev,
                                   const std::vector<Observation>& warm) {
  const BayesSettings& b = s.bayes;
  const int d = static_cast<int>(p.coordinates.size());
  const long max_n = b.max_evaluations;
  BayesSearchResult result;
  result.warm_start_evaluations = static_cast<long>(warm.size());
  result.initial_design = static_cast<int>(std::min<long>(b.initial_design.value_or(2 * d + 2), max_n));
  // A warm start that already holds successful evaluations still gets its own design: the
  // warm points may cover another part of the box.
  if (result.initial_design > 0) {
    std::vector<Proposal> design;
    for (auto& x : latin_hypercube(result.initial_design, d, b.seed))
      design.push_back({x, Stage::initial, s.seed});
    ev.evaluate_batch(design);
  }
  for (long round = 0; static_cast<long>(ev.evaluations().size()) < max_n; ++round) {
    std::vector<Observation> obs = warm;
    for (auto& o : observations_of(ev.evaluations())) obs.push_back(std::move(o));
    const int q =
        static_cast<int>(std::min<long>(b.batch_size, max_n - static_cast<long>(ev.evaluations().size())));
    BayesRound rec;
    rec.evaluations_before = static_cast<long>(ev.evaluations().size());
    rec.proposed = q;
    std::vector<Proposal> batch;
    const LogMisfitData lm = log_misfit_data(obs);
    if (lm.data.y.size() < 2) {
      // Nothing to model yet (every evaluation failed): more of the design, from the next seed.
      for (auto& x : latin_hypercube(q, d, b.seed + 7919 * static_cast<std::uint64_t>(round + 1)))
        batch.push_back({x, Stage::bayes, s.seed});
      ev.evaluate_batch(batch);
      result.rounds.push_back(rec);
      continue;
    }
    const search::GaussianProcess gp =
        fit_surrogate(b.kernel, lm.data, b.seed + static_cast<std::uint64_t>(round) + 1);
    const Feasibility feasible(obs, gp.hyperparameters().length_scales);
    // Incumbent: the evaluated point of lowest surrogate mean (noise-aware, unlike the lowest
    // observation); the polish also starts from the three best.
    std::vector<std::pair<double, Eigen::Index>> ranked;
    for (Eigen::Index i = 0; i < lm.data.x.rows(); ++i)
      ranked.emplace_back(gp.predict(lm.data.x.row(i).transpose()).mean, i);
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const auto& a, const auto& c) { return a.first < c.first; });
    const Eigen::VectorXd incumbent = lm.data.x.row(ranked.front().second).transpose();
    double f_best = ranked.front().first;
    rec.incumbent_log_misfit = f_best;
    rec.noise_sd = std::sqrt(gp.hyperparameters().nugget + lm.pooled_variance);
    std::vector<Eigen::VectorXd> starts;
    for (std::size_t k = 0; k < std::min<std::size_t>(3, ranked.size()); ++k)
      starts.push_back(lm.data.x.row(ranked[k].second).transpose());

    // Kriging believer: each proposal joins the data at its predicted mean (hyperparameters kept).
    search::TrainingData believed = lm.data;
    std::optional<search::GaussianProcess> current;
    for (int j = 0; j < q; ++j) {
      const search::GaussianProcess& g = current ? *current : gp;
      if (j + 1 == q && q >= 2) {
        // The last slot exploits: the minimum of the surrogate's mean, unless it is a point
        // already evaluated (then the acquisition's choice), so the search also converges.
        const Maximum m = maximise(
            [&](const Eigen::VectorXd& x) {
              return -gp.predict(x).mean + std::log(std::max(feasible(x), 1e-300));
            },
            d, starts);
        bool known = false;
        for (Eigen::Index i = 0; i < believed.x.rows(); ++i)
          known = known || same_point(believed.x.row(i).transpose(), m.x);
        if (!known) {
          batch.push_back({std::vector<double>(m.x.data(), m.x.data() + d), Stage::bayes, s.seed});
          break;
        }
      }
      const Maximum m = maximise(
          [&](const Eigen::VectorXd& x) { return acquisition(b, g, x, f_best) * feasible(x); }, d, starts);
      if (j == 0) {
        rec.best_acquisition = m.value;
        // Replicate policy: when the noise is as large as the improvement expected, a new seed at
        // the incumbent tells more than a new point.
        std::vector<std::uint64_t> seeds;
        for (const auto& o : obs)
          if (same_point(o.x, incumbent)) seeds.push_back(o.seed);
        if (rec.noise_sd >= m.value && static_cast<int>(seeds.size()) < b.max_seeds_per_point) {
          std::uint64_t seed = s.seed;
          while (std::find(seeds.begin(), seeds.end(), seed) != seeds.end()) ++seed;
          batch.push_back({std::vector<double>(incumbent.data(), incumbent.data() + d), Stage::bayes, seed});
          rec.replicate = true;
          continue;
        }
      }
      batch.push_back({std::vector<double>(m.x.data(), m.x.data() + d), Stage::bayes, s.seed});
      if (j + 1 == q) break;
      const double mu = g.predict(m.x).mean;
      const Eigen::Index n = believed.x.rows();
      believed.x.conservativeResize(n + 1, Eigen::NoChange);
      believed.x.row(n) = m.x.transpose();
      believed.y.conservativeResize(n + 1);
      believed.y(n) = mu;
      believed.noise_variance.conservativeResize(n + 1);
      believed.noise_variance(n) = lm.pooled_variance;
      f_best = std::min(f_best, mu);
      current.emplace(b.kernel, believed, gp.hyperparameters());
    }
    result.rounds.push_back(rec);
    ev.evaluate_batch(batch);
  }
  return result;
}

} // namespace calidem::calib
