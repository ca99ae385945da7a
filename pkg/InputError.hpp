// Bad input: an exception whose message names the body, the parameter, its value and the allowed range.
#pragma once

#include <stdexcept>
#include <string>

namespace gcd {

class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace gcd
