// hvctl: the command-line client (../shared/spec/commands.md).
// Exit codes: 0 done; 1 failed or refused; 2 usage error or invalid input
// file; 3 no daemon answered within the timeout.
//
// Offline: scene check, scene default, model check. Over DDS (docs/api.md):
// status, scene load, scan, push, explore, model get|list|watch.

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>
#include <CLI/CLI.hpp>

#include "devices/scene/scene_json.h"
#include "server/dds/rpc_client.h"
#include "solver/core/format_error.h"
#include "solver/model/model_dot.h"
#include "solver/model/model_export.h"
#include "solver/model/model_json.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitInvalid = 2;
constexpr int kExitNoDaemon = 3;

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

int ExitOf(hv::dds::Code c) {
  switch (c) {
    case hv::dds::Code::kOk:
      return kExitOk;
    case hv::dds::Code::kInvalid:
      return kExitInvalid;
    case hv::dds::Code::kNoDaemon:
      return kExitNoDaemon;
    default:
      return kExitFailed;
  }
}

// Progress on stderr: a bar on a terminal, plain lines otherwise.
void ShowProgress(double f, const std::string& stage) {
  // The daemon repeats the last stage as a heartbeat: a plain log shows it once.
  static std::string last;
  const std::string line = std::to_string(static_cast<int>(100 * f)) + stage;
  if (line == last) return;
  last = line;
  if (isatty(fileno(stderr))) {
    const int filled = static_cast<int>(20 * f);
    std::fprintf(stderr, "\r[%s%s] %3.0f%% %-60.60s%s", std::string(filled, '#').c_str(),
                 std::string(20 - filled, ' ').c_str(), 100 * f, stage.c_str(), f >= 1 ? "\n" : "");
  } else {
    std::fprintf(stderr, "%3.0f%% %s\n", 100 * f, stage.c_str());
  }
}

std::string Render(const hv::model::Model& m, const std::string& format) {
  if (format == "dot") return hv::model::ModelToDot(m);
  if (format == "urdf") return hv::model::ModelToUrdf(m);
  if (format == "sdf") return hv::model::ModelToSdf(m);
  return hv::model::ModelToJsonText(m);
}

std::vector<double> Numbers(const std::string& text) {
  std::vector<double> v;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = text.find(',', at);
    const std::string part =
        text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    try {
      std::size_t used = 0;
      v.push_back(std::stod(part, &used));
      if (used != part.size()) return {};
    } catch (const std::exception&) {
      return {};
    }
    if (comma == std::string::npos) break;
    at = comma + 1;
  }
  return v;
}

void PrintWarnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
}

template <typename Check>
int RunCheck(Check&& check) {
  std::vector<std::string> warnings;
  try {
    check(&warnings);
  } catch (const hv::FormatError& e) {
    PrintWarnings(warnings);
    std::cerr << e.what() << "\n";
    return kExitInvalid;
  }
  PrintWarnings(warnings);
  std::cout << "ok\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvctl: the Haptic Vision command-line client"};
  app.require_subcommand(1);
  int domain = 0;
  double timeout_s = 10.0;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--timeout", timeout_s, "seconds to wait for a daemon")
      ->check(CLI::PositiveNumber);

  std::string scene_file, model_file;
  auto* scene = app.add_subcommand("scene", "scene files");
  scene->require_subcommand(1);
  auto* scene_check = scene->add_subcommand("check", "validate an hv-scene/1 file offline");
  scene_check->add_option("FILE", scene_file, "scene file")->required();
  auto* scene_default =
      scene->add_subcommand("default", "print the built-in default scene (hvd without --scene)");

  auto* scene_load = scene->add_subcommand("load", "put the emulators on another scene file");
  scene_load->add_option("FILE", scene_file, "scene file (on the daemon's host)")->required();

  auto* model = app.add_subcommand("model", "models");
  model->require_subcommand(1);
  auto* model_check = model->add_subcommand("check", "validate an hv-model/1 file offline");
  model_check->add_option("FILE", model_file, "model file")->required();
  std::string model_scene, format = "json";
  std::int64_t version = 0;
  auto* model_get = model->add_subcommand("get", "print the latest (or a given) model of a scene");
  model_get->add_option("SCENE", model_scene, "scene (default: the daemon's current scene)");
  model_get->add_option("--format", format, "json, dot, urdf or sdf")
      ->check(CLI::IsMember({"json", "dot", "urdf", "sdf"}));
  model_get->add_option("--version", version, "a stored version (default: the latest)")
      ->check(CLI::PositiveNumber);
  std::string convert_format = "urdf";
  auto* model_convert = model->add_subcommand(
      "convert", "print an hv-model/1 file as json, dot, urdf or sdf (offline)");
  model_convert->add_option("FILE", model_file, "model file")->required();
  model_convert->add_option("--format", convert_format, "json, dot, urdf (default) or sdf")
      ->check(CLI::IsMember({"json", "dot", "urdf", "sdf"}));
  auto* model_list = model->add_subcommand("list", "every stored scene and its latest version");
  auto* model_watch =
      model->add_subcommand("watch", "print each new model version as one JSON line");
  model_watch->add_option("SCENE", model_scene, "only this scene");

  double wait_s = 0;
  auto* status = app.add_subcommand("status", "the daemon's state");
  status->add_option("--wait", wait_s, "wait this long for a daemon to answer")
      ->check(CLI::NonNegativeNumber);
  bool json = false;
  auto* scan = app.add_subcommand("scan", "observe, carve, decompose: the initial graph");
  scan->add_flag("--json", json, "print the model");
  auto* explore = app.add_subcommand("explore", "scan, then push until every arc is settled");
  explore->add_flag("--json", json, "print the model");
  std::string object, direction, point;
  double distance = 0;
  auto* cancel = app.add_subcommand("cancel", "cancel the running device job and every queued one");
  auto* push = app.add_subcommand("push", "push one object");
  push->add_option("OBJECT", object, "model object id")->required();
  push->add_option("--direction", direction, "DX,DY");
  push->add_option("--point", point, "X,Y,Z (finger start, outside every object)");
  push->add_option("--distance", distance, "finger travel after contact, m")
      ->check(CLI::PositiveNumber);
  push->add_flag("--json", json, "print the model");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInvalid;
  }

  if (scene_check->parsed()) {
    return RunCheck([&](std::vector<std::string>* w) { hv::scene::LoadSceneFile(scene_file, w); });
  }
  if (scene_default->parsed()) {
    std::cout << hv::scene::SceneToJsonText(hv::scene::DefaultScene());
    return kExitOk;
  }
  if (model_convert->parsed()) {
    try {
      const hv::model::Model m = hv::model::LoadModelFile(model_file);
      std::cout << Render(m, convert_format);
      return kExitOk;
    } catch (const hv::FormatError& e) {
      std::cerr << e.what() << "\n";
      return kExitInvalid;
    } catch (const std::invalid_argument& e) {
      std::cerr << "hvctl: " << model_file << ": " << e.what() << "\n";
      return kExitInvalid;
    }
  }
  if (model_check->parsed()) {
    return RunCheck([&](std::vector<std::string>* w) { hv::model::LoadModelFile(model_file, w); });
  }

  // Everything below talks to the daemon.
  hv::dds::Call call;
  bool patient = false;
  if (status->parsed()) {
    call.op = hv::dds::Op::kStatus;
    if (wait_s > 0) timeout_s = wait_s;
  } else if (scene_load->parsed()) {
    call.op = hv::dds::Op::kSceneLoad;
    call.scene = std::filesystem::absolute(scene_file).string();
    patient = true;
  } else if (scan->parsed() || explore->parsed()) {
    call.op = scan->parsed() ? hv::dds::Op::kScan : hv::dds::Op::kExplore;
    patient = true;  // waits as long as the job makes progress
  } else if (push->parsed()) {
    call.op = hv::dds::Op::kPush;
    call.object = object;
    call.distance = distance;
    if (!direction.empty()) {
      const auto d = Numbers(direction);
      if (d.size() != 2 || !std::isfinite(d[0]) || !std::isfinite(d[1]) ||
          (d[0] == 0 && d[1] == 0)) {
        std::cerr << "hvctl: --direction: must be DX,DY, finite and not zero, got \"" << direction
                  << "\"\n";
        return kExitInvalid;
      }
      call.direction = Eigen::Vector2d(d[0], d[1]);
    }
    if (!point.empty()) {
      const auto p = Numbers(point);
      if (p.size() != 3 || !std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        std::cerr << "hvctl: --point: must be X,Y,Z and finite, got \"" << point << "\"\n";
        return kExitInvalid;
      }
      call.point = Eigen::Vector3d(p[0], p[1], p[2]);
    }
    patient = true;
  } else if (cancel->parsed()) {
    call.op = hv::dds::Op::kCancel;
    call.object = "*";  // every client's jobs, not only this process's (it has none)
  } else if (model_get->parsed()) {
    call.op = hv::dds::Op::kModelGet;
    call.scene = model_scene;
    call.version = version;
  } else if (model_list->parsed()) {
    call.op = hv::dds::Op::kModelList;
  } else if (!model_watch->parsed()) {
    std::cerr << app.help();
    return kExitInvalid;
  }
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  try {
    hv::dds::RpcClient client(domain);
    if (model_watch->parsed()) {
      client.Watch(
          [&](const hv::model::Model& m) {
            if (model_scene.empty() || m.scene == model_scene) {
              std::cout << hv::model::ModelToJsonText(m, -1) << std::endl;
            }
            return true;
          },
          [] { return g_stop.load(); });
      return kExitOk;
    }
    const auto timeout = std::chrono::milliseconds(static_cast<long>(timeout_s * 1000));
    // Ctrl-C (or SIGTERM) during a job cancels it on the daemon.
    const hv::dds::Answer a =
        client.Send(call, timeout, patient, ShowProgress, [] { return g_stop.load(); });
    if (a.code != hv::dds::Code::kOk) {
      std::cerr << "hvctl: " << hv::dds::CodeName(a.code) << ": " << a.message << "\n";
      return ExitOf(a.code);
    }
    if (status->parsed()) {
      std::cout << "daemon: " << a.state << "; scene: " << a.scene << "\n";
    } else if (model_list->parsed()) {
      for (const auto& m : a.models)
        std::cout << m.scene << " version " << m.version
                  << (m.complete ? " complete" : " incomplete") << " (" << m.versions
                  << " stored)\n";
    } else if (model_get->parsed() && a.model) {
      std::cout << Render(*a.model, format);
    } else if (scene_load->parsed()) {
      std::cout << "scene " << a.scene << " loaded\n";
    } else if (cancel->parsed()) {
      std::cout << a.message << "\n";
    } else if (json && a.model) {
      std::cout << hv::model::ModelToJsonText(*a.model);
    } else if (a.model) {
      std::cout << a.model->scene << " version " << a.model->version
                << (a.model->complete ? " complete" : " incomplete") << "\n";
    }
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "hvctl: " << e.what() << "\n";
    return kExitFailed;
  }
}
