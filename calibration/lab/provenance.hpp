#pragma once
// Where a result came from: program version, git commit of the build, machine, time.
#include <nlohmann/json.hpp>

namespace calidem::lab {

/// {"calidem_version", "git_commit", "hardware_threads", "hostname", "time_utc"}.
nlohmann::json provenance();

} // namespace calidem::lab
