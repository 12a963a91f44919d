// hvd: the Haptic Vision daemon (../shared/spec/commands.md, docs/api.md).
//   hvd [--scene FILE] [--domain N] [--store PATH] [--config FILE] [--log-level LEVEL]
//       [--log-format text|json] [--queue-limit N] [--heartbeat S]
//   hvd --scene FILE --once scan|explore
// Without --once: the DDS service on the emulators until SIGINT or SIGTERM.
// With --once: the job on the emulators, the hv-model/1 JSON on stdout,
// progress on stderr; the same pipeline code.

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include <unistd.h>
#include <iostream>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "server/jobs/explore_job.h"
#include "server/jobs/scan_job.h"
#include "server/service/daemon.h"
#include "server/service/json_log.h"
#include "server/store/model_store.h"
#include "solver/core/format_error.h"
#include "solver/core/json_cursor.h"
#include "solver/model/model_json.h"
#include "solver/scan/pictures.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitInvalid = 2;

// The configuration file (docs/api.md, config/hvd.json): the same settings
// as the flags, which win when both are given.
struct Config {
  std::optional<int> domain, queue_limit;
  std::optional<std::string> store, scene, log_level, log_format, dds_config;
  std::optional<double> heartbeat_s;
};

Config LoadConfig(const std::string& path, std::vector<std::string>* warnings) {
  const nlohmann::json doc = hv::ParseJsonText(hv::ReadTextFile(path), path);
  const hv::JsonCursor c(doc, path);
  c.ExpectObject();
  c.CollectUnknownKeys({"domain", "store", "scene", "log_level", "log_format", "queue_limit",
                        "heartbeat_s", "dds_config"},
                       warnings);
  Config cfg;
  if (auto d = c.OptionalMember("domain")) cfg.domain = static_cast<int>(d->IntegerInRange(0, 232));
  if (auto v = c.OptionalMember("store")) cfg.store = v->String();
  if (auto v = c.OptionalMember("scene")) cfg.scene = v->String();
  if (auto v = c.OptionalMember("log_level")) {
    const std::string level = v->String();
    if (level != "trace" && level != "debug" && level != "info" && level != "warn" &&
        level != "error")
      v->Fail("must be one of trace, debug, info, warn, error, got \"" + level + "\"");
    cfg.log_level = level;
  }
  if (auto v = c.OptionalMember("log_format")) {
    const std::string f = v->String();
    if (f != "text" && f != "json") v->Fail("must be \"text\" or \"json\", got \"" + f + "\"");
    cfg.log_format = f;
  }
  if (auto v = c.OptionalMember("queue_limit"))
    cfg.queue_limit = static_cast<int>(v->IntegerInRange(0, 1000));
  if (auto v = c.OptionalMember("heartbeat_s")) cfg.heartbeat_s = v->NumberInRange(0.05, 60.0);
  if (auto v = c.OptionalMember("dds_config")) cfg.dds_config = v->String();
  return cfg;
}

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvd: the Haptic Vision daemon"};
  std::string scene_file, once, store, config, log_level = "info", log_format = "text";
  int domain = 0;
  hv::service::DaemonOptions defaults;
  int queue_limit = defaults.queue_limit;
  double heartbeat_s = defaults.heartbeat_s;
  app.add_option("--scene", scene_file,
                 "hv-scene/1 file the emulators act on (default: the built-in scene)");
  app.add_option("--once", once, "run one job without DDS and print the model")
      ->check(CLI::IsMember({"scan", "explore"}));
  std::string pictures, dds_config;
  app.add_option("--dds-config", dds_config,
                 "Cyclone DDS configuration (XML, or file:// URIs, comma separated) instead of "
                 "CYCLONEDDS_URI; e.g. a DDS Security fragment from scripts/security-setup");
  app.add_option("--pictures", pictures,
                 "with --once: write pictures into DIR (scan: volume slices; both: the graph as "
                 "DOT, SVG, PNG; explore: one camera frame per push with the tracked marks)");
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--store", store, "where models persist");
  app.add_option("--config", config, "configuration file");
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.add_option("--log-format", log_format, "text (one line each) or json (one object each)")
      ->check(CLI::IsMember({"text", "json"}));
  app.add_option("--queue-limit", queue_limit,
                 "device jobs that may wait behind the running one (default 8)")
      ->check(CLI::Range(0, 1000));
  app.add_option("--heartbeat", heartbeat_s,
                 "seconds between progress heartbeats of running and queued jobs (default 2)")
      ->check(CLI::Range(0.05, 60.0));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInvalid;
  }

  if (!config.empty()) {
    try {
      std::vector<std::string> warnings;
      const Config cfg = LoadConfig(config, &warnings);
      for (const auto& w : warnings) std::cerr << "hvd: warning: " << w << "\n";
      if (cfg.domain && app.count("--domain") == 0) domain = *cfg.domain;
      if (cfg.store && app.count("--store") == 0) store = *cfg.store;
      if (cfg.scene && app.count("--scene") == 0) scene_file = *cfg.scene;
      if (cfg.log_level && app.count("--log-level") == 0) log_level = *cfg.log_level;
      if (cfg.log_format && app.count("--log-format") == 0) log_format = *cfg.log_format;
      if (cfg.queue_limit && app.count("--queue-limit") == 0) queue_limit = *cfg.queue_limit;
      if (cfg.heartbeat_s && app.count("--heartbeat") == 0) heartbeat_s = *cfg.heartbeat_s;
      if (cfg.dds_config && app.count("--dds-config") == 0) dds_config = *cfg.dds_config;
    } catch (const hv::FormatError& e) {
      std::cerr << e.what() << "\n";
      return kExitInvalid;
    }
  }
  hv::scene::Scene scene;
  try {
    scene = scene_file.empty() ? hv::scene::DefaultScene() : hv::scene::LoadSceneFile(scene_file);
  } catch (const hv::FormatError& e) {
    std::cerr << e.what() << "\n";
    return kExitInvalid;
  }
  if (once.empty()) {
    // Logs on stderr: one line each, or one JSON object each.
    auto logger = spdlog::stderr_color_mt("hvd");
    spdlog::set_default_logger(logger);
    if (log_format == "json")
      spdlog::set_formatter(hv::service::MakeJsonLogFormatter("hvd"));
    else
      spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %l hvd: %v");
    spdlog::set_level(spdlog::level::from_str(log_level));
    struct sigaction sa {};
    sa.sa_handler = OnSignal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    try {
      hv::service::DaemonOptions o;
      o.domain = domain;
      o.store_path = store.empty() ? hv::store::DefaultStorePath() : store;
      o.scene = scene;
      o.queue_limit = queue_limit;
      o.heartbeat_s = heartbeat_s;
      o.dds_config = dds_config;
      hv::service::Daemon daemon(o);
      daemon.Run(g_stop);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return kExitFailed;
    }
    spdlog::info("stopped");
    return kExitOk;
  }

  hv::devices::EmulatedRig rig(scene);
  // Progress on stderr: a bar on a terminal, plain lines otherwise.
  const bool tty = isatty(fileno(stderr));
  const std::string tag = "[" + once + "]";
  auto progress = [tty, &tag](double f, const std::string& stage) {
    if (tty) {
      const int filled = static_cast<int>(20 * f);
      std::fprintf(stderr, "\r[%s%s] %3.0f%% %-60s%s", std::string(filled, '#').c_str(),
                   std::string(20 - filled, ' ').c_str(), 100 * f, stage.c_str(),
                   f >= 1.0 ? "\n" : "");
    } else {
      std::fprintf(stderr, "%s %3.0f%% %s\n", tag.c_str(), 100 * f, stage.c_str());
    }
  };
  const hv::jobs::Devices devices{rig.range_sensor(), rig.camera(), rig.manipulator()};
  if (once == "explore") {
    const auto explored =
        hv::jobs::RunExplore(devices, scene.name, {}, progress, !pictures.empty());
    if (!explored.ok()) {
      std::cerr << "hvd: " << explored.error << "\n";
      return kExitFailed;
    }
    for (const auto& p : explored.value->pushes)
      std::cerr << "hvd: pushed " << p.object << ": " << p.outcome << "\n";
    if (!pictures.empty()) {
      try {
        std::filesystem::create_directories(pictures);
        for (const auto& f : hv::scan::WriteGraphPictures(explored.value->model, pictures))
          std::cerr << "hvd: wrote " << f << "\n";
        for (const auto& f : hv::jobs::WritePushPictures(*explored.value, pictures))
          std::cerr << "hvd: wrote " << f << "\n";
      } catch (const std::exception& e) {
        std::cerr << "hvd: " << e.what() << "\n";
        return kExitFailed;
      }
    }
    std::cout << hv::model::ModelToJsonText(explored.value->model);
    return kExitOk;
  }
  const auto out = hv::jobs::RunScan(devices, scene.name, {}, progress);
  if (!out.ok()) {
    std::cerr << "hvd: " << out.error << "\n";
    return kExitFailed;
  }
  if (!pictures.empty()) {
    try {
      std::filesystem::create_directories(pictures);
      const std::string slices = (std::filesystem::path(pictures) / "volume-slices.png").string();
      hv::scan::WriteVolumeSlices(out.value->volume, slices);
      std::cerr << "hvd: wrote " << slices << "\n";
      for (const auto& f : hv::scan::WriteGraphPictures(out.value->model, pictures))
        std::cerr << "hvd: wrote " << f << "\n";
    } catch (const std::exception& e) {
      std::cerr << "hvd: " << e.what() << "\n";
      return kExitFailed;
    }
  }
  std::cout << hv::model::ModelToJsonText(out.value->model);
  return kExitOk;
}
