#include "calibration/lab/provenance.hpp"

#include "git_commit.hpp"

#include <chrono>
#include <ctime>
#include <thread>
#include <unistd.h>

#ifndef CALIDEM_VERSION
#define CALIDEM_VERSION "0.1.0"
#endif

namespace calidem::lab {

nlohmann::json provenance() {
  char host[256] = {0};
  gethostname(host, sizeof host - 1);
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return {{"calidem_version", CALIDEM_VERSION},
          {"git_commit", CALIDEM_GIT_COMMIT},
          {"hardware_threads", std::thread::hardware_concurrency()},
          {"hostname", host},
          {"time_utc", when}};
}

} // namespace calidem::lab
