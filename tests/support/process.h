#pragma once
// Running the project's programs from tests. A started process is always
// stopped: ChildProcess kills its process group in the destructor, so a
// failing assertion never leaves a daemon behind.

#include <string>
#include <vector>

namespace hv::testing {

struct CommandResult {
  int exit_code = -1;  ///< -1 when killed or not started
  bool timed_out = false;
  std::string out;
  std::string err;
};

/// Runs `argv` to completion (killed after `timeout_s`), capturing both streams.
CommandResult RunCommand(const std::vector<std::string>& argv, double timeout_s = 30.0);

/// The path of a program in build/bin.
std::string BinPath(const std::string& program);

}  // namespace hv::testing
