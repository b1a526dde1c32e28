#include "calibration/calib/sensitivity.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace calidem::calib {

namespace {

// Uniform integer in [0, n) and uniform real in [0, 1) from the raw generator, so that the
// design does not depend on the standard library's distribution implementations.
std::size_t below(std::mt19937_64& g, std::size_t n) {
  return static_cast<std::size_t>(g() % n);
}
double unit(std::mt19937_64& g) {
  return static_cast<double>(g() >> 11) / 9007199254740992.0;
}

std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * double(i + j);
    i = j + 1;
  }
  return r;
}

} // namespace

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size() || a.size() < 2)
    throw std::invalid_argument("spearman: needs two equal series of >= 2");
  const auto ra = ranks(a), rb = ranks(b);
  const double n = double(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n,
               mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0;
}

namespace {
BatchFunction one_by_one(const VectorFunction& f) {
  return [&f](const std::vector<std::vector<double>>& points) {
    std::vector<std::vector<double>> y;
    for (const auto& x : points) y.push_back(f(x));
    return y;
  };
}
} // namespace

MorrisResult morris(const VectorFunction& f, std::size_t k, const MorrisSettings& s) {
  return morris(one_by_one(f), k, s);
}

LhsResult latin_hypercube(const VectorFunction& f, std::size_t k, const LhsSettings& s) {
  return latin_hypercube(one_by_one(f), k, s);
}

MorrisResult morris(const BatchFunction& f, std::size_t k, const MorrisSettings& s) {
  if (k == 0 || s.trajectories < 2 || s.levels < 2 || s.levels % 2 != 0)
    throw std::invalid_argument(
        "morris: needs parameters, >= 2 trajectories and an even number of levels >= 2");
  std::mt19937_64 gen(s.seed);
  const double p = s.levels;
  const double delta = p / (2 * (p - 1));
  // Base values: the grid levels from which a step of +delta stays in the box.
  std::vector<double> base_levels;
  for (int i = 0; i < s.levels; ++i)
    if (i / (p - 1) + delta <= 1 + 1e-12) base_levels.push_back(i / (p - 1));
  // The whole design first (it does not depend on the outputs), then one batch evaluation.
  std::vector<std::vector<double>> points;
  std::vector<std::vector<std::size_t>> orders;
  for (int t = 0; t < s.trajectories; ++t) {
    std::vector<double> x(k);
    for (auto& xi : x) xi = base_levels[below(gen, base_levels.size())];
    std::vector<std::size_t> order(k);
    std::iota(order.begin(), order.end(), 0);
    for (std::size_t i = k; i > 1; --i) std::swap(order[i - 1], order[below(gen, i)]);
    points.push_back(x);
    for (const std::size_t i : order) {
      x[i] += delta;
      points.push_back(x);
    }
    orders.push_back(order);
  }
  const std::vector<std::vector<double>> ys = f(points);
  if (ys.size() != points.size())
    throw std::runtime_error("morris: the model returned the wrong number of results");
  std::vector<std::vector<std::vector<double>>> effects(
      ys.front().size(), std::vector<std::vector<double>>(k)); // [output][parameter][trajectory]
  MorrisResult res;
  res.evaluations = static_cast<int>(points.size());
  for (std::size_t t = 0; t < orders.size(); ++t) {
    const std::size_t first = t * (k + 1);
    for (std::size_t step = 0; step < k; ++step) {
      const std::vector<double>& y = ys[first + step];
      const std::vector<double>& y2 = ys[first + step + 1];
      if (y2.size() != y.size()) throw std::runtime_error("morris: the number of outputs changed");
      for (std::size_t o = 0; o < y.size(); ++o)
        if (std::isfinite(y[o]) && std::isfinite(y2[o]))
          effects[o][orders[t][step]].push_back((y2[o] - y[o]) / delta);
    }
  }
  for (const auto& per_output : effects) {
    std::vector<double> mu, mu_star, sigma;
    std::vector<int> used;
    for (const auto& e : per_output) {
      const double n = double(e.size());
      double m = 0, ma = 0;
      for (const double v : e) m += v / n, ma += std::abs(v) / n;
      double ss = 0;
      for (const double v : e) ss += (v - m) * (v - m);
      const double none = std::nan("");
      mu.push_back(e.empty() ? none : m);
      mu_star.push_back(e.empty() ? none : ma);
      sigma.push_back(e.empty() ? none : e.size() > 1 ? std::sqrt(ss / (n - 1)) : 0);
      used.push_back(static_cast<int>(e.size()));
    }
    res.mu.push_back(mu);
    res.mu_star.push_back(mu_star);
    res.sigma.push_back(sigma);
    res.effects_used.push_back(used);
  }
  return res;
}

LhsResult latin_hypercube(const BatchFunction& f, std::size_t k, const LhsSettings& s) {
  if (k == 0 || s.samples < 3)
    throw std::invalid_argument("latin_hypercube: needs parameters and >= 3 samples");
  std::mt19937_64 gen(s.seed);
  const auto n = static_cast<std::size_t>(s.samples);
  LhsResult r;
  r.x.assign(n, std::vector<double>(k));
  for (std::size_t j = 0; j < k; ++j) {
    std::vector<std::size_t> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    for (std::size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[below(gen, i)]);
    for (std::size_t i = 0; i < n; ++i) r.x[i][j] = (double(perm[i]) + unit(gen)) / double(n);
  }
  r.y = f(r.x);
  if (r.y.size() != r.x.size())
    throw std::runtime_error("latin_hypercube: the model returned the wrong number of results");
  const std::size_t m = r.y.front().size();
  for (std::size_t o = 0; o < m; ++o) {
    std::vector<std::size_t> finite;
    for (std::size_t i = 0; i < n; ++i)
      if (std::isfinite(r.y[i].at(o))) finite.push_back(i);
    std::vector<double> yo;
    for (const std::size_t i : finite) yo.push_back(r.y[i][o]);
    std::vector<double> c;
    for (std::size_t j = 0; j < k; ++j) {
      std::vector<double> xj;
      for (const std::size_t i : finite) xj.push_back(r.x[i][j]);
      c.push_back(finite.size() >= 3 ? spearman(xj, yo) : std::nan(""));
    }
    r.spearman.push_back(c);
    r.samples_used.push_back(static_cast<int>(finite.size()));
  }
  return r;
}

} // namespace calidem::calib
