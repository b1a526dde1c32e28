#pragma once
// The one exception type for bad input. It carries the path of the offending input
// ("study.json: parameters[2].upper") so that the message tells the user what to change.
#include <stdexcept>
#include <string>

namespace dem {

class InputError : public std::runtime_error {
public:
  InputError(const std::string& where, const std::string& what)
      : std::runtime_error(where.empty() ? what : where + ": " + what), where_(where) {}
  const std::string& where() const { return where_; }

private:
  std::string where_;
};

} // namespace dem
