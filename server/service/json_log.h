#pragma once
// Structured logs: one JSON object per line, for log shippers
// (`hvd --log-format json`):
//   {"time":"2026-12-13T14:30:02.123Z","level":"info","program":"hvd","thread":1234,"msg":"..."}

#include <memory>
#include <string>

#include <spdlog/formatter.h>

namespace hv::service {

std::unique_ptr<spdlog::formatter> MakeJsonLogFormatter(const std::string& program);

}  // namespace hv::service
