#pragma once
// Global sensitivity of model outputs to parameters, on the unit box of the scaled parameters:
// - Morris elementary effects (Morris 1991, with the mu* of Campolongo et al. 2007): r random
//   one-at-a-time trajectories on a p-level grid, step Delta = p / (2 (p - 1)); per parameter
//   and output mu (mean effect), mu* (mean absolute effect: importance) and sigma (its standard
//   deviation: nonlinearity or interaction). Effects are per unit of the unit box, i.e. per
//   whole bound range. Cost r (k + 1) evaluations.
// - Latin hypercube sampling with Spearman rank correlations between each parameter and output
//   (monotone association, robust to the scaling of either).
// The generator is local and seeded (std::mt19937_64): the same seed gives the same design.
// A non-finite output (a failed model run) is left out of what needs it: the elementary effects
// that end at it, the output's rank correlations; mu, mu*, sigma or rho is NaN when none is left
// (or, for rho, fewer than 3 samples).
#include <cstdint>
#include <functional>
#include <vector>

namespace calidem::calib {

/// Model outputs at a point of the unit box (the same number of outputs at every point).
using VectorFunction = std::function<std::vector<double>(const std::vector<double>& unit_x)>;
/// Outputs at many points at once (the designs do not depend on the outputs, so a model can
/// evaluate a whole design concurrently); result i belongs to point i.
using BatchFunction =
    std::function<std::vector<std::vector<double>>(const std::vector<std::vector<double>>& unit_points)>;

struct MorrisSettings {
  int trajectories = 10;
  int levels = 4; // even, >= 2
  std::uint64_t seed = 1;
};

struct MorrisResult {
  // [output][parameter]
  std::vector<std::vector<double>> mu, mu_star, sigma;
  std::vector<std::vector<int>> effects_used; // elementary effects with both ends finite
  int evaluations = 0;
};

MorrisResult morris(const BatchFunction& f, std::size_t parameters, const MorrisSettings& s);
MorrisResult morris(const VectorFunction& f, std::size_t parameters, const MorrisSettings& s);

struct LhsSettings {
  int samples = 50;
  std::uint64_t seed = 1;
};

struct LhsResult {
  std::vector<std::vector<double>> x;        // [sample][parameter], unit box
  std::vector<std::vector<double>> y;        // [sample][output]
  std::vector<std::vector<double>> spearman; // [output][parameter]
  std::vector<int> samples_used;             // [output]: samples where it is finite
};

LhsResult latin_hypercube(const BatchFunction& f, std::size_t parameters, const LhsSettings& s);
LhsResult latin_hypercube(const VectorFunction& f, std::size_t parameters, const LhsSettings& s);

/// Spearman rank correlation (average ranks for ties); 0 if either is constant.
double spearman(const std::vector<double>& a, const std::vector<double>& b);

} // namespace calidem::calib
