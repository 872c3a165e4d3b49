#pragma once
// A malformed command line (command_line.hpp): an unknown flag, a missing or repeated one, a bad
// value, flags that conflict. Its message names the flag at fault; every program exits 2 on it.
#include <stdexcept>

namespace dilatancy::command_line {

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dilatancy::command_line
