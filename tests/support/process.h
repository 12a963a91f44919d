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

/// A DDS domain id in [first, first + count) that no other process on this
/// machine holds: an exclusive lock on /tmp/hv-test-domain-ID.lock, kept
/// until this process exits (even when it crashes). Test processes that ctest
/// runs side by side once took their id from their pid modulo the range and
/// met on one domain (one test's `hvctl cancel` cancelled another's explore).
/// Throws when every id in the range is held.
int ClaimDomain(int first, int count);

/// A program running in the background in its own process group, its
/// stderr into a file. The destructor kills the group and reaps it.
class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool running();
  int pid() const { return pid_; }
  void Signal(int signal);
  /// The exit code once it exits within `timeout_s`; -1 otherwise.
  int Wait(double timeout_s);
  std::string Stderr() const;
  std::string Stdout() const;

 private:
  int pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  std::string out_path_, err_path_;
};

}  // namespace hv::testing
