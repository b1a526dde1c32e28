#pragma once
// Runs a Python reference (scikit-learn, emcee) on the same problem as the C++ under test: the
// input goes to it as a JSON file, its answer comes back as one. A missing package is a failure,
// not a skip, so that a machine without them cannot pass these tests unnoticed.
#include "tests/temp_dir.hpp"

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace calidem::test {

inline nlohmann::json run_python_reference(const std::string& script, const nlohmann::json& input) {
  const TempDir dir;
  const std::string in = dir.write("input.json", input.dump());
  const std::string out = dir.path("output.json");
  const std::string log = dir.path("log.txt");
  // Debian's interpreter: the packages are python3-sklearn and python3-emcee, not pip's.
  const std::string command = "/usr/bin/python3 " + std::string(CALIDEM_SOURCE_DIR) + "/tests/search/" +
                              script + " " + in + " " + out + " > " + log + " 2>&1";
  const int rc = std::system(command.c_str());
  if (rc != 0) {
    std::ifstream l(log);
    const std::string text((std::istreambuf_iterator<char>(l)), std::istreambuf_iterator<char>());
    throw std::runtime_error(script +
                             " failed (install python3-sklearn and python3-emcee: "
                             "scripts/install-deps.sh):\n" +
                             text);
  }
  std::ifstream o(out);
  return nlohmann::json::parse(o);
}

/// A matrix as the rows a reference script reads from its JSON input.
inline std::vector<std::vector<double>> rows(const Eigen::MatrixXd& m) {
  std::vector<std::vector<double>> r(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) r[static_cast<std::size_t>(i)].push_back(m(i, j));
  return r;
}

} // namespace calidem::test
