#include "calibration/calib/calibrate.hpp"

#include "calibration/calib/bayes_search.hpp"
#include "calibration/calib/concurrent.hpp"
#include "calibration/calib/core_slots.hpp"
#include "calibration/calib/ept_runs.hpp"
#include "calibration/calib/lab_test_model.hpp"
#include "calibration/calib/posterior.hpp"
#include "calibration/calib/problems.hpp"
#include "calibration/calib/runs_lock.hpp"
#include "calibration/calib/standin_model.hpp"
#include "calibration/calib/warm_start.hpp"
#include "calibration/data/sample_statistics.hpp"
#include "calibration/lab/provenance.hpp"
#include "dem/input_error.hpp"
#include "dem/io/durable_file.hpp"
#include "dem/io/sha256.hpp"
#include "dem/simulation_error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include <nlopt.hpp>

namespace calidem::calib {

namespace {

/// Where a coordinate's search starts (SI): its moisture content's own start, else the
/// parameter's; none: the centre of the box.
std::optional<double> start_of(const Study& s, const Coordinate& c) {
  if (c.mc) {
    const auto& own = s.moisture[*c.mc].start;
    if (const auto it = own.find(c.parameter); it != own.end()) return it->second;
  }
  return s.free[c.parameter].start;
}

/// Thrown inside the objective to stop after the budget of new evaluations; NLopt turns every
/// exception into a generic failure, so the runner keeps the real cause and rethrows it.
struct BudgetReached {};

/// The budget of new evaluations, shared by problems that run at once.
class Budget {
public:
  explicit Budget(long left) : left_(left) {}
  /// Takes one evaluation from the budget; false when it is spent (a negative budget is
  /// unlimited) or the calibration is stopping.
  bool take() {
    const std::lock_guard<std::mutex> lock(m_);
    if (left_ == 0 || stopping_) return false;
    if (left_ > 0) --left_;
    return true;
  }
  /// An error that stops the calibration: the other problems start nothing new.
  void stop() {
    const std::lock_guard<std::mutex> lock(m_);
    stopping_ = true;
  }

private:
  std::mutex m_;
  long left_;
  bool stopping_ = false;
};

class Runner : public BatchEvaluator {
public:
  /// `inner`: how the moisture contents of one evaluation share this problem's cores; each of
  /// them computes on one of `cores`.
  Runner(const Study& s, const Model& m, History& h, const Problem& p, Budget& budget, bool progress,
         Concurrency inner, CoreSlots& cores)
      : study_(s), model_(m), history_(h), problem_(p), budget_(budget), progress_(progress), inner_(inner),
        cores_(cores), replay_(h.records(p.name)) {
    shape_.dimension = p.coordinates.size();
    for (const std::size_t mc : p.mcs) shape_.levels.push_back(s.moisture[mc].sigma_1.size());
  }

  const EvaluationRecord& evaluate(const std::vector<double>& x, Stage stage, std::uint64_t seed) {
    const std::size_t index = all_.size();
    if (replayed(index, x, stage, seed)) return all_.back();
    if (!budget_.take()) throw BudgetReached{};
    record(compute(x, stage, seed, index));
    return all_.back();
  }

  /// The batch's points each on its own thread (the core tokens bound how many compute at
  /// once), appended to the history in proposal order: the history does not depend on which
  /// finished first. A batch cut by the budget records its first points, then stops.
  void evaluate_batch(const std::vector<Proposal>& batch) override {
    std::size_t k = 0;
    while (k < batch.size() && replayed(all_.size(), batch[k].x, batch[k].stage, batch[k].seed)) ++k;
    std::vector<Proposal> todo;
    bool budget_reached = false;
    for (; k < batch.size(); ++k) {
      if (!budget_.take()) {
        budget_reached = true;
        break;
      }
      todo.push_back(batch[k]);
    }
    std::vector<EvaluationRecord> done(todo.size());
    const std::size_t first = all_.size();
    run_concurrently(todo.size(), {static_cast<int>(todo.size()), inner_.dem_threads}, [&](std::size_t i) {
      done[i] = compute(todo[i].x, todo[i].stage, todo[i].seed, first + i);
    });
    for (auto& r : done) record(std::move(r));
    if (budget_reached) throw BudgetReached{};
  }

  const std::vector<EvaluationRecord>& evaluations() const override { return all_; }

  /// Whether evaluation `index` is answered from the history (then it is appended to all_); a
  /// recorded evaluation of another point, stage or seed is an error.
  bool replayed(std::size_t index, const std::vector<double>& x, Stage stage, std::uint64_t seed) {
    if (index < replay_.size()) {
      const EvaluationRecord& r = replay_[index];
      bool same = r.stage == stage && r.seed == seed && r.x.size() == x.size();
      for (std::size_t i = 0; same && i < x.size(); ++i) same = std::abs(r.x[i] - x[i]) <= 1e-12;
      if (!same)
        throw dem::InputError(history_.path(),
                              "problem " + problem_.name + ", evaluation " + std::to_string(index) +
                                  ": the history recorded another point, stage or seed than this "
                                  "study asks for (a changed study or program?); move the history "
                                  "away or use another --runs folder");
      ++replayed_;
      all_.push_back(r);
      return true;
    }
    return false;
  }

  /// Computes evaluation `index` (not recorded). Only a simulation failure is a result.
  EvaluationRecord compute(const std::vector<double>& x, Stage stage, std::uint64_t seed, std::size_t index) {
    const auto t0 = std::chrono::steady_clock::now();
    EvaluationRecord r;
    r.stage = stage;
    r.x = x;
    r.seed = seed;
    // The moisture contents of one evaluation are independent runs: at once, on this problem's cores.
    const std::size_t n = problem_.mcs.size();
    r.moisture.resize(n);
    std::vector<std::string> errors(n);
    // Only a simulation failure is a result (a failed point); anything else (an I/O error, a
    // damaged file, a bug) stops the calibration with nothing recorded for this evaluation, so
    // that the same command gives the same answer once the cause is removed.
    try {
      run_concurrently(n, inner_, [&](std::size_t k) {
        const MoistureTarget& t = study_.moisture[problem_.mcs[k]];
        MoistureRecord& mr = r.moisture[k];
        mr.parameters = parameters_at(study_, problem_, problem_.mcs[k], x);
        try {
          CoreSlots::Held core(cores_, !model_.takes_core_itself());
          ModelInput in{mr.parameters, t.sigma_1, t.k0_stress,
                        problem_.name + "_e" + std::to_string(index) + "_" + mc_name(t.mc_percent), &core};
          mr.outputs = model_.evaluate(in, seed);
          mr.terms = compute_misfit(study_, t, mr.outputs).terms;
        } catch (const dem::SimulationError& e) {
          errors[k] = mc_name(t.mc_percent) + ": " + e.what();
        }
      });
    } catch (...) {
      budget_.stop();
      std::fprintf(stderr,
                   "  %s #%zu: stopped, nothing recorded for it (rerun the same command once the cause "
                   "is removed)\n",
                   problem_.name.c_str(), index);
      throw;
    }
    for (const auto& e : errors)
      if (!e.empty() && r.ok) {
        r.ok = false;
        r.error = e; // the first moisture content that failed
      }
    if (r.ok) {
      for (const auto& mr : r.moisture) {
        r.terms.flow_function += mr.terms.flow_function;
        r.terms.bulk_density += mr.terms.bulk_density;
        r.terms.k0 += mr.terms.k0;
      }
      r.misfit = r.terms.total();
    } else {
      for (auto& mr : r.moisture) mr = {mr.parameters, {}, {}};
      r.misfit = study_.failure_penalty;
    }
    r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

  /// Appends a computed evaluation to the history (durably) and to all_.
  void record(EvaluationRecord r) {
    const std::size_t index = all_.size();
    try {
      history_.append(problem_.name, shape_, r);
    } catch (const dem::io::IoError& e) {
      budget_.stop();
      std::fprintf(stderr, "  %s #%zu: stopped, %s (rerun the same command once the cause is removed)\n",
                   problem_.name.c_str(), index,
                   e.replaced() ? "the evaluation is in the history, whose last rename may not be durable"
                                : "nothing recorded for it");
      throw;
    }
    ++computed_;
    if (progress_)
      std::printf("  %s #%zu (%s, seed %llu): %s; misfit %.6g%s  [%.1f s]\n", problem_.name.c_str(), index,
                  to_string(r.stage).c_str(), static_cast<unsigned long long>(r.seed),
                  describe_point(study_, problem_, r.x).c_str(), r.misfit,
                  r.ok ? "" : (" FAILED: " + r.error).c_str(), r.wall_s);
    all_.push_back(std::move(r));
  }

  /// Best successful search evaluation at the study's seed (not replicates, nor the Bayesian
  /// search's replicate seeds: common random numbers make only those comparable); ties keep
  /// the first.
  std::optional<std::size_t> best() const {
    std::optional<std::size_t> b;
    for (std::size_t i = 0; i < all_.size(); ++i) {
      if (!all_[i].ok || all_[i].stage == Stage::replicate || all_[i].seed != study_.seed) continue;
      if (!b || all_[i].misfit < all_[*b].misfit) b = i;
    }
    return b;
  }

  /// One NLopt stage from x; returns NLopt's result as text. Exceptions from the objective
  /// (budget, history mismatch, I/O) are rethrown with their own type.
  std::string run_stage(const SearchStage& st, Stage stage, std::vector<double>& x) {
    const std::size_t n = x.size();
    nlopt::algorithm alg = nlopt::GN_DIRECT_L;
    if (st.algorithm == "DIRECT_L")
      alg = nlopt::GN_DIRECT_L;
    else if (st.algorithm == "CRS2")
      alg = nlopt::GN_CRS2_LM;
    else if (st.algorithm == "ISRES")
      alg = nlopt::GN_ISRES;
    else if (st.algorithm == "BOBYQA")
      alg = nlopt::LN_BOBYQA;
    else if (st.algorithm == "COBYLA")
      alg = nlopt::LN_COBYLA;
    else if (st.algorithm == "SBPLX")
      alg = nlopt::LN_SBPLX;
    nlopt::opt opt(alg, static_cast<unsigned>(n));
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    // NLopt's first call is its start point. For a local stage after a global one that is the
    // best point found, already evaluated (read back at no cost): it does not count against the
    // stage's budget, so max_evaluations new points are searched.
    const bool start_evaluated =
        stage == Stage::local && std::any_of(all_.begin(), all_.end(), [&](const EvaluationRecord& r) {
          return r.ok && r.stage != Stage::replicate && r.x == x;
        });
    opt.set_maxeval(st.max_evaluations + (start_evaluated ? 1 : 0));
    if (st.xtol_rel > 0) opt.set_xtol_rel(st.xtol_rel);
    if (st.ftol_rel > 0) opt.set_ftol_rel(st.ftol_rel);
    if (st.ftol_abs > 0) opt.set_ftol_abs(st.ftol_abs);
    if (stage == Stage::local) opt.set_initial_step(st.initial_step);
    struct Context {
      Runner* self;
      Stage stage;
      std::exception_ptr cause;
    } ctx{this, stage, nullptr};
    opt.set_min_objective(
        [](unsigned, const double* xs, double*, void* data) -> double {
          auto* c = static_cast<Context*>(data);
          // NLopt may ask again after a forced stop (DIRECT does): the first cause stands.
          if (c->cause) throw nlopt::forced_stop();
          try {
            const std::vector<double> v(xs, xs + c->self->shape_.dimension);
            return c->self->evaluate(v, c->stage, c->self->study_.seed).misfit;
          } catch (...) {
            c->cause = std::current_exception();
            throw nlopt::forced_stop();
          }
        },
        &ctx);
    // NLopt's generator (CRS2, ISRES) is process-wide: seed it per stage so a replay asks the same points.
    nlopt::srand(study_.seed);
    double f = 0;
    try {
      const nlopt::result res = opt.optimize(x, f);
      // Whatever NLopt made of the forced stop (DIRECT reports one at its first point as a
      // normal end), the objective's own exception is the outcome.
      if (ctx.cause) std::rethrow_exception(ctx.cause);
      switch (res) {
      case nlopt::SUCCESS:
        return "SUCCESS";
      case nlopt::STOPVAL_REACHED:
        return "STOPVAL_REACHED";
      case nlopt::FTOL_REACHED:
        return "FTOL_REACHED";
      case nlopt::XTOL_REACHED:
        return "XTOL_REACHED";
      case nlopt::MAXEVAL_REACHED:
        return "MAXEVAL_REACHED";
      case nlopt::MAXTIME_REACHED:
        return "MAXTIME_REACHED";
      default:
        return "result " + std::to_string(static_cast<int>(res));
      }
    } catch (const nlopt::roundoff_limited&) {
      if (ctx.cause) std::rethrow_exception(ctx.cause);
      return "ROUNDOFF_LIMITED (the best point found is still used)";
    } catch (const std::exception& e) {
      if (ctx.cause) std::rethrow_exception(ctx.cause);
      throw std::runtime_error("NLopt " + st.algorithm + " (" + to_string(stage) + " stage of " +
                               problem_.name + ") failed: " + e.what());
    }
  }

  const std::vector<EvaluationRecord>& all() const { return all_; }
  long computed() const { return computed_; }
  long replayed() const { return replayed_; }

private:
  const Study& study_;
  const Model& model_;
  History& history_;
  const Problem& problem_;
  Budget& budget_;
  bool progress_;
  Concurrency inner_;
  CoreSlots& cores_;
  std::vector<EvaluationRecord> replay_;
  std::vector<EvaluationRecord> all_;
  ProblemShape shape_;
  long computed_ = 0, replayed_ = 0;
};

/// The report of problem p, its outcome, and the report and fitted point of each of its
/// moisture contents.
report::ProblemReport problem_report(const Study& s, const Problem& p, const Runner& run,
                                     std::vector<report::StageReport> stages,
                                     std::vector<report::MoistureReport>& moisture_out,
                                     ProblemOutcome& outcome, std::vector<FittedMoisture>& fitted_out) {
  const auto& all = run.all();
  const auto b = run.best();
  report::ProblemReport pr;
  pr.name = p.name;
  for (const std::size_t m : p.mcs) pr.moisture_mc_percent.push_back(s.moisture[m].mc_percent);
  pr.dimension = p.coordinates.size();
  pr.stages = std::move(stages);
  pr.evaluations = all.size();
  pr.computed_this_run = run.computed();
  pr.replayed_from_history = run.replayed();
  for (std::size_t i = 0; i < all.size(); ++i)
    if (!all[i].ok) {
      ++pr.failed;
      if (pr.failures.size() < 20) pr.failures.push_back({i, all[i].error});
    }
  for (const auto& r : all) pr.evaluation_wall_s += r.wall_s;
  outcome = {p.name, b.has_value(), 0, {}, static_cast<long>(all.size()), pr.evaluation_wall_s};
  if (!b) return pr;
  const EvaluationRecord& best = all[*b];
  outcome.misfit = best.misfit;
  outcome.terms = best.terms;
  report::BestEvaluation& be = pr.best.emplace();
  be.index = *b;
  be.misfit = best.misfit;
  be.terms = best.terms;
  for (std::size_t i = 0; i < p.coordinates.size(); ++i) {
    const auto& c = p.coordinates[i];
    const FreeParameter& f = s.free[c.parameter];
    be.free_parameters.push_back({f.name, f.parameter->unit, from_unit(f, best.x[i]), best.x[i],
                                  best.x[i] < 1e-6 || best.x[i] > 1 - 1e-6,
                                  c.mc ? std::optional<double>(s.moisture[*c.mc].mc_percent) : std::nullopt});
  }
  for (std::size_t k = 0; k < p.mcs.size(); ++k) {
    const MoistureTarget& t = s.moisture[p.mcs[k]];
    const MoistureRecord& mr = best.moisture[k];
    const MoistureMisfit mm = compute_misfit(s, t, mr.outputs);
    fitted_out.push_back({t.mc_percent, mr.parameters, mm.terms, mm.flow_function_r2});
    report::MoistureReport e;
    e.mc_percent = t.mc_percent;
    e.problem = p.name;
    e.parameters = report_values(mr.parameters);
    e.terms = mm.terms;
    e.flow_function_r2 = mm.flow_function_r2;
    e.residuals = mm.points;
    e.bulk_density_from_mc_percent = t.bulk_density_mc;
    e.k0_from_mc_percent = t.k0_mc;
    // Replicates: the fitted point with other seeds, as an estimate of the packing noise.
    report::Replicates& rep = e.replicates;
    rep.misfit_of_problem = {best.misfit};
    rep.seeds = {best.seed};
    std::vector<std::vector<double>> rep_su(t.sigma_1.size(), std::vector<double>{});
    for (std::size_t l = 0; l < t.sigma_1.size(); ++l) rep_su[l].push_back(mr.outputs.sigma_u[l]);
    for (const auto& r : all) {
      if (r.stage != Stage::replicate) continue;
      rep.seeds.push_back(r.seed);
      rep.misfit_of_problem.push_back(r.misfit);
      if (!r.ok) continue;
      for (std::size_t l = 0; l < t.sigma_1.size(); ++l)
        rep_su[l].push_back(r.moisture[k].outputs.sigma_u[l]);
    }
    rep.misfit_mean = data::mean(rep.misfit_of_problem);
    rep.misfit_sd = data::sample_sd(rep.misfit_of_problem);
    for (const auto& v : rep_su) rep.sigma_u_sd.push_back(data::sample_sd(v));
    moisture_out.push_back(std::move(e));
  }
  return pr;
}

} // namespace

double from_unit(const FreeParameter& f, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (f.log) return std::exp(std::log(f.lower) + u * (std::log(f.upper) - std::log(f.lower)));
  return f.lower + u * (f.upper - f.lower);
}

double to_unit(const FreeParameter& f, double v) {
  if (f.log) return (std::log(v) - std::log(f.lower)) / (std::log(f.upper) - std::log(f.lower));
  return (v - f.lower) / (f.upper - f.lower);
}

std::unique_ptr<Model> make_model(const Study& s, const std::string& runs_dir, RunProgress progress) {
  if (s.model == "standin") return std::make_unique<StandinModel>(s.standin_noise, s.standin_delay_s);
  return std::make_unique<LabTestModel>(s.fidelity, s.test_spec, s.threads,
                                        (std::filesystem::path(runs_dir) / "evaluations").string(),
                                        s.file + ".test_spec", progress, store_in(runs_dir));
}

CalibrationResult calibrate(const Study& s, const Model& model, const CalibrationOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunsLock writer(o.runs_dir, "calidem calibrate " + s.file);
  History history((std::filesystem::path(o.runs_dir) / "history.h5").string(), s.source.dump(2));
  Budget budget(o.max_new_evaluations);
  CalibrationResult result;
  const auto problems_def = make_problems(s);
  // Independent problems run at once. NLopt's generator (CRS2, ISRES) is process-wide and
  // seeded per stage, so studies that use one run their problems one after another.
  const bool random_search = s.global.algorithm == "CRS2" || s.global.algorithm == "ISRES";
  const EvaluationSlots slots = evaluation_slots(o.cores, s.threads, o.pool);
  const bool overlap = slots.may_overlap;
  const int cores = slots.cores;
  const int threads = slots.threads_per_evaluation;
  const Concurrency plan = plan_concurrency(problems_def.size(), cores, threads, overlap && !random_search);
  // A joint problem's moisture contents share the cores of its worker (the RNG is not involved).
  std::size_t most_mcs = 1;
  for (const Problem& p : problems_def) most_mcs = std::max(most_mcs, p.mcs.size());
  const Concurrency inner = plan_concurrency(most_mcs, std::max(1, cores / plan.workers), threads, overlap);
  // The plans fix how many evaluations compute at once (one per core token); every problem and
  // every moisture content gets its own thread, so while one waits for an evaluation another
  // problem computes (or reads a finished one back) a third computes (core_slots.hpp).
  // The Bayesian search computes a batch of points at once (bayes_search.hpp): its plan shares
  // the cores between every moisture content of every point of the batch of every problem.
  const bool bayes = s.search_method == "bayes";
  const Concurrency batch_plan = plan_concurrency(
      problems_def.size() * most_mcs * std::size_t(s.bayes.batch_size), cores, s.threads, overlap);
  CoreSlots core_tokens(bayes ? batch_plan.workers : plan.workers * inner.workers);
  const Concurrency problem_threads{plan.workers > 1 || bayes ? static_cast<int>(problems_def.size()) : 1,
                                    plan.dem_threads};
  const Concurrency mc_threads{inner.workers > 1 || bayes ? static_cast<int>(most_mcs) : 1,
                               bayes ? batch_plan.dem_threads : inner.dem_threads};
  struct Outcome {
    report::ProblemReport problem;
    std::vector<report::MoistureReport> moisture;
    ProblemOutcome summary;
    std::vector<FittedMoisture> fitted;
    std::vector<EvaluationRecord> own, warm; // what the report's EPT run counts rest on
    long computed = 0, replayed = 0;
    bool budget_reached = false;
  };
  std::vector<Outcome> outcomes(problems_def.size());
  run_concurrently(problems_def.size(), problem_threads, [&](std::size_t k) {
    const Problem& p = problems_def[k];
    Outcome& out = outcomes[k];
    Runner run(s, model, history, p, budget, o.progress, mc_threads, core_tokens);
    std::vector<report::StageReport> stages;
    std::vector<double> x(p.coordinates.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      const auto start = start_of(s, p.coordinates[i]);
      x[i] = start ? to_unit(s.free[p.coordinates[i].parameter], *start) : 0.5;
    }
    try {
      std::optional<BayesSearchResult> searched;
      WarmStart warm;
      if (bayes) {
        warm = load_warm_start(s, p, history.path());
        std::vector<Observation> warm_obs;
        for (const auto& r : warm.records)
          warm_obs.push_back(
              {Eigen::Map<const Eigen::VectorXd>(r.x.data(), static_cast<Eigen::Index>(r.x.size())), r.ok,
               r.misfit, r.seed});
        searched = run_bayes_search(s, p, run, warm_obs);
        stages.push_back(
            {"bayes",
             "GP-" + std::string(s.bayes.acquisition == Acquisition::expected_improvement ? "EI" : "LCB"),
             "MAXEVAL_REACHED", run.all().size()});
      }
      if (!bayes && s.global.algorithm != "none") {
        const std::size_t before = run.all().size();
        const std::string res = run.run_stage(s.global, Stage::global, x);
        stages.push_back({"global", s.global.algorithm, res, run.all().size() - before});
      }
      if (!bayes && s.local.algorithm != "none") {
        if (const auto b = run.best()) x = run.all()[*b].x;
        const std::size_t before = run.all().size();
        const std::string res = run.run_stage(s.local, Stage::local, x);
        stages.push_back({"local", s.local.algorithm, res, run.all().size() - before});
      }
      if (const auto b = run.best()) {
        const std::vector<double> xb = run.all()[*b].x;
        for (int r = 1; r < s.replicates; ++r) run.evaluate(xb, Stage::replicate, s.seed + std::uint64_t(r));
      }
      out.problem = problem_report(s, p, run, std::move(stages), out.moisture, out.summary, out.fitted);
      if (searched) {
        // The Bayesian search's own sections (bayes_search.hpp, posterior.hpp, warm_start.hpp).
        std::vector<EvaluationRecord> data = warm.records;
        data.insert(data.end(), run.all().begin(), run.all().end());
        out.problem.search_sections["bayes"] = searched->to_json();
        out.problem.search_sections["warm_start"] = warm.to_json();
        const Posterior post = sample_posterior(s, p, data, model, s.model == "standin");
        out.problem.search_sections["posterior"] = post.to_json();
        if (post.samples > 0) out.problem.posterior_samples = post.samples_file(p.name);
      }
      out.own = run.all();
      out.warm = std::move(warm.records);
    } catch (const BudgetReached&) {
      out.budget_reached = true;
    }
    out.computed = run.computed();
    out.replayed = run.replayed();
  });
  bool budget_reached = false;
  report::CalibrationReport& rep = result.report;
  for (Outcome& out : outcomes) {
    result.computed += out.computed;
    result.replayed += out.replayed;
    budget_reached = budget_reached || out.budget_reached;
    rep.problems.push_back(std::move(out.problem));
    for (auto& m : out.moisture) rep.moisture.push_back(std::move(m));
    result.problems.push_back(out.summary);
    for (const auto& f : out.fitted) result.moisture.push_back(f);
  }
  if (budget_reached) {
    result.complete = false;
    result.report = {};
    return result;
  }
  // A study lists each moisture content once (study.cpp).
  std::stable_sort(rep.moisture.begin(), rep.moisture.end(),
                   [](const report::MoistureReport& a, const report::MoistureReport& b) {
                     return a.mc_percent < b.mc_percent;
                   });
  std::stable_sort(
      result.moisture.begin(), result.moisture.end(),
      [](const FittedMoisture& a, const FittedMoisture& b) { return a.mc_percent < b.mc_percent; });
  MisfitTerms total;
  double misfit = 0, eval_wall = 0;
  long evaluations = 0;
  for (const ProblemOutcome& p : result.problems) {
    evaluations += p.evaluations;
    eval_wall += p.evaluation_wall_s;
    if (!p.fitted) continue;
    misfit += p.misfit;
    total.flow_function += p.terms.flow_function;
    total.bulk_density += p.terms.bulk_density;
    total.k0 += p.terms.k0;
  }
  result.misfit = misfit;
  result.terms = total;
  result.evaluations = evaluations;
  result.complete = true;
  rep.study = s.name;
  rep.study_file = {s.file, dem::io::sha256_file(s.file)};
  rep.data_files = {{s.lab_data_file, dem::io::sha256_file(s.lab_data_file)}};
  rep.model = model.name();
  if (s.model == "lab") rep.fidelity = s.fidelity;
  rep.provenance = lab::provenance();
  rep.cores = std::thread::hardware_concurrency();
  rep.concurrency = {plan.workers, inner.workers, inner.dem_threads, std::nullopt};
  if (o.pool.workers > 0) rep.concurrency.pool = report::PoolUsed{o.pool.workers, o.pool.threads_per_worker};
  rep.misfit = misfit;
  rep.terms = total;
  rep.evaluations = evaluations;
  rep.evaluations_computed_this_run = result.computed;
  rep.evaluations_replayed_from_history = result.replayed;
  if (s.model == "lab") {
    std::vector<ProblemEvaluations> runs;
    for (std::size_t k = 0; k < problems_def.size(); ++k)
      runs.push_back({&problems_def[k], &outcomes[k].own, &outcomes[k].warm});
    const EptRunCount ept = count_ept_runs(s, runs);
    rep.ept_runs_computed = ept.computed;
    rep.ept_runs_reused = ept.reused;
  }
  rep.evaluation_wall_s = eval_wall;
  rep.wall_s_this_run = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep.history = history.path();
  rep.study_source = s.source;
  return result;
}

} // namespace calidem::calib
