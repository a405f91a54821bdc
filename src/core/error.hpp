#pragma once
// Errors the user can fix (bad parameter file, bad option): reported as one
// line and exit code 2, never as a crash.
#include <stdexcept>
#include <string>

namespace kilonova {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

inline constexpr int exit_code_input_error = 2;

}  // namespace kilonova
