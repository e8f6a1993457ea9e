#pragma once
// Host-only: the one exception type raycode throws for bad input and exceeded limits.
#include <stdexcept>
#include <string>

namespace raycode {

struct Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace raycode
