#include "solver/core/check.h"

#include <cstdio>
#include <cstdlib>

namespace hv::internal {

void DemandFailed(const char* condition, const char* file, int line, const std::string& detail) {
  std::fprintf(stderr, "%s:%d: invariant broken: %s%s%s\n", file, line, condition,
               detail.empty() ? "" : ": ", detail.c_str());
  std::fflush(stderr);
  std::abort();
}

}  // namespace hv::internal
