#pragma once
// Error policy (see CONVENTIONS.md):
//  - HV_THROW_UNLESS: bad input to a library function; throws std::invalid_argument
//    naming the failed condition.
//  - HV_DEMAND: a broken invariant (a bug); always on, aborts with file, line and
//    the condition.

#include <sstream>
#include <stdexcept>
#include <string>

namespace hv::internal {

[[noreturn]] void DemandFailed(const char* condition, const char* file, int line,
                               const std::string& detail);

}  // namespace hv::internal

#define HV_THROW_UNLESS(condition, message)                   \
  do {                                                        \
    if (!(condition)) {                                       \
      std::ostringstream hv_throw_os_;                        \
      hv_throw_os_ << message << " (failed: " #condition ")"; \
      throw std::invalid_argument(hv_throw_os_.str());        \
    }                                                         \
  } while (false)

#define HV_DEMAND(condition, detail)                                                     \
  do {                                                                                   \
    if (!(condition)) {                                                                  \
      std::ostringstream hv_demand_os_;                                                  \
      hv_demand_os_ << detail;                                                           \
      ::hv::internal::DemandFailed(#condition, __FILE__, __LINE__, hv_demand_os_.str()); \
    }                                                                                    \
  } while (false)
