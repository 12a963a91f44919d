#include "server/service/json_log.h"

#include <chrono>
#include <ctime>

#include <spdlog/details/log_msg.h>
#include <nlohmann/json.hpp>

namespace hv::service {
namespace {

class JsonLogFormatter final : public spdlog::formatter {
 public:
  explicit JsonLogFormatter(std::string program) : program_(std::move(program)) {}

  void format(const spdlog::details::log_msg& msg, spdlog::memory_buf_t& dest) override {
    using namespace std::chrono;
    const auto t = system_clock::to_time_t(msg.time);
    const auto ms = duration_cast<milliseconds>(msg.time.time_since_epoch()).count() % 1000;
    std::tm utc{};
    gmtime_r(&t, &utc);
    char stamp[40];
    const std::size_t n = std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &utc);
    std::snprintf(stamp + n, sizeof stamp - n, ".%03dZ", static_cast<int>(ms));
    const auto level = spdlog::level::to_string_view(msg.level);
    const nlohmann::json line = {
        {"time", stamp},
        {"level", std::string(level.data(), level.size())},
        {"program", program_},
        {"thread", msg.thread_id},
        {"msg", std::string(msg.payload.data(), msg.payload.size())},
    };
    // Replace, not throw, on bytes that are not UTF-8 (a file name, say).
    const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    dest.append(text.data(), text.data() + text.size());
    dest.push_back('\n');
  }

  std::unique_ptr<spdlog::formatter> clone() const override {
    return std::make_unique<JsonLogFormatter>(program_);
  }

 private:
  std::string program_;
};

}  // namespace

std::unique_ptr<spdlog::formatter> MakeJsonLogFormatter(const std::string& program) {
  return std::make_unique<JsonLogFormatter>(program);
}

}  // namespace hv::service
