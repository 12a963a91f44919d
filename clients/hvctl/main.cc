// hvctl: the command-line client (../shared/spec/commands.md).
// Exit codes: 0 done; 1 failed or refused; 2 usage error or invalid input
// file; 3 no daemon answered within the timeout.
//
// This build has the offline commands (scene check, scene default, model
// check); the commands that talk to hvd arrive with the daemon.

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "devices/scene/scene_json.h"
#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitInvalid = 2;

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

  auto* model = app.add_subcommand("model", "models");
  model->require_subcommand(1);
  auto* model_check = model->add_subcommand("check", "validate an hv-model/1 file offline");
  model_check->add_option("FILE", model_file, "model file")->required();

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
  if (model_check->parsed()) {
    return RunCheck([&](std::vector<std::string>* w) { hv::model::LoadModelFile(model_file, w); });
  }
  std::cerr << app.help();
  return kExitInvalid;
}
