// hvsim: a simulator client (../shared/spec/commands.md, docs/simulator.md).
//   hvsim [--domain N] [--scene-name NAME] [--model FILE] [--haptic SCRIPT] [--duration S]
//         [--rate HZ] [--realtime|--fast]
// Subscribes to rt/hv/model (the latest version at once), or loads a stored
// model, builds the virtual space and runs it with a haptic loop; a new
// version is built beside the running loop and swapped in between two ticks.
// At the end: one JSON line per object, then the hand and the loop.

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "clients/sim/haptic_loop.h"
#include "clients/sim/haptic_script.h"
#include "clients/sim/virtual_space.h"
#include "server/dds/model_subscriber.h"
#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitFailed = 1;
constexpr int kExitInvalid = 2;
constexpr int kExitNoDaemon = 3;

std::atomic<bool> g_stop{false};
extern "C" void OnSignal(int) { g_stop = true; }

void Describe(const hv::sim::VirtualSpace& space) {
  std::fprintf(stderr, "hvsim: %s version %lld: %zu bodies\n", space.scene().c_str(),
               static_cast<long long>(space.version()), space.bodies().size());
  for (const auto& b : space.bodies()) {
    std::fprintf(stderr, "hvsim:   %s on %s: %s%s, %.3f kg%s, friction %.2f (%s)\n", b.id.c_str(),
                 b.parent.c_str(), std::string(hv::ToString(b.type)).c_str(),
                 b.liftable ? " (liftable)" : "", b.mass_kg,
                 b.mass_default ? " (default: volume x density)" : "", b.friction,
                 b.friction_source.c_str());
  }
}

// New versions from the subscriber thread, built there, taken by the loop.
struct Mailbox {
  std::mutex mutex;
  std::unique_ptr<hv::sim::VirtualSpace> next;
  std::atomic<bool> full{false};
  void Put(std::unique_ptr<hv::sim::VirtualSpace> s) {
    std::lock_guard<std::mutex> lock(mutex);
    next = std::move(s);
    full = true;
  }
  std::unique_ptr<hv::sim::VirtualSpace> Take() {
    std::lock_guard<std::mutex> lock(mutex);
    full = false;
    return std::move(next);
  }
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hvsim: the virtual space simulator"};
  int domain = 0;
  std::string scene_name, model_file, haptic_file;
  double duration = -1, rate = 1000.0, wait_s = 10.0;
  bool realtime = false, fast = false;
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--scene-name", scene_name, "run this scene's models (default: the first seen)");
  app.add_option("--model", model_file, "run a stored hv-model/1 file instead of subscribing");
  app.add_option("--haptic", haptic_file, "an hv-haptic/1 script for the virtual hand");
  app.add_option("--duration", duration,
                 "simulated seconds (default: the script's end + 0.5 s, else 10; 0: until "
                 "interrupted)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--rate", rate, "haptic loop rate, Hz")->check(CLI::Range(100.0, 20000.0));
  app.add_option("--wait", wait_s, "seconds to wait for the first model")
      ->check(CLI::NonNegativeNumber);
  double spin_us = hv::sim::LoopOptions{}.spin_us;
  app.add_option("--spin-us", spin_us,
                 "real time: spin this long before each tick instead of sleeping (a period or "
                 "more: never sleep, one core busy; fewer misses on virtual machines)")
      ->check(CLI::Range(0.0, 1.0e6));
  auto* rt = app.add_flag("--realtime", realtime, "pace the loop to the wall clock");
  app.add_flag("--fast", fast, "run as fast as it can (the default)")->excludes(rt);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitInvalid;
  }

  std::optional<hv::sim::ScriptedHand> hand;
  try {
    if (!haptic_file.empty()) {
      std::vector<std::string> warnings;
      hand.emplace(hv::sim::LoadHapticScript(haptic_file, &warnings));
      for (const auto& w : warnings) std::cerr << "hvsim: warning: " << w << "\n";
    }
  } catch (const hv::FormatError& e) {
    std::cerr << e.what() << "\n";
    return kExitInvalid;
  }
  if (duration < 0) duration = hand ? hand->script().end_s() + 0.5 : 10.0;
  // Physics steps of at most 1 ms: one per tick at 1 kHz and above.
  const int substeps = std::max(1, static_cast<int>(std::ceil(1000.0 / rate - 1e-9)));
  const double step_s = 1.0 / (rate * substeps);

  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  std::unique_ptr<hv::sim::VirtualSpace> space;
  Mailbox mailbox;
  std::unique_ptr<hv::dds::ModelSubscriber> subscriber;
  std::thread listener;
  std::atomic<bool> listening{true};
  try {
    if (!model_file.empty()) {
      space = std::make_unique<hv::sim::VirtualSpace>(hv::model::LoadModelFile(model_file), step_s);
    } else {
      subscriber = std::make_unique<hv::dds::ModelSubscriber>(domain);
      const auto until = std::chrono::steady_clock::now() +
                         std::chrono::milliseconds(static_cast<long>(wait_s * 1000));
      while (!space && !g_stop && std::chrono::steady_clock::now() < until) {
        auto m = subscriber->Next(std::chrono::milliseconds(100));
        if (!m || (!scene_name.empty() && m->scene != scene_name)) continue;
        space = std::make_unique<hv::sim::VirtualSpace>(*m, step_s);
      }
      if (!space) {
        std::cerr << "hvsim: no model"
                  << (scene_name.empty() ? "" : " of scene \"" + scene_name + "\"")
                  << " arrived on domain " << domain << " within " << wait_s << " s\n";
        return kExitNoDaemon;
      }
      // Later versions are built on this thread, beside the loop.
      listener = std::thread([&, scene = space->scene(), latest = space->version()]() mutable {
        while (listening) {
          auto m = subscriber->Next(std::chrono::milliseconds(100));
          if (!m || m->scene != scene || m->version <= latest) continue;
          try {
            mailbox.Put(std::make_unique<hv::sim::VirtualSpace>(*m, step_s));
            latest = m->version;
          } catch (const std::invalid_argument& e) {
            std::cerr << "hvsim: version " << m->version << " cannot be simulated: " << e.what()
                      << "; keeping version " << latest << "\n";
          }
        }
      });
    }
  } catch (const hv::FormatError& e) {
    std::cerr << e.what() << "\n";
    return kExitInvalid;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hvsim: the model cannot be simulated: " << e.what() << "\n";
    return kExitInvalid;
  } catch (const std::exception& e) {
    std::cerr << "hvsim: " << e.what() << "\n";
    return kExitFailed;
  }
  Describe(*space);

  const hv::sim::Coupling coupling =
      hand ? hv::sim::Coupling{hand->script().stiffness_n_m, hand->script().damping_ns_m}
           : hv::sim::Coupling{};
  std::optional<std::string> grasped;
  if (hand) {
    grasped = space->Grasp(hand->script().grasp_at, coupling);
    std::fprintf(stderr, "hvsim: hand closed on %s\n",
                 grasped ? grasped->c_str() : "nothing (it moves alone)");
  }
  int rebuilds = 0;
  hv::sim::LoopOptions options;
  options.rate_hz = rate;
  options.realtime = realtime;
  options.spin_us = spin_us;
  options.duration_s = duration > 0 ? duration : 1e9;
  const hv::sim::LoopStats stats = hv::sim::RunLoop(
      options,
      [&](std::int64_t, double t) {
        if (mailbox.full) {
          // Swap between two ticks; the hand closes again where it is now.
          space = mailbox.Take();
          ++rebuilds;
          if (hand) grasped = space->Grasp(hand->Position(t), coupling);
          std::fprintf(stderr, "hvsim: rebuilt on version %lld at t = %.3f s\n",
                       static_cast<long long>(space->version()), t);
        }
        for (int k = 0; k < substeps; ++k) {
          const double tk = t + k * step_s;
          const Eigen::Vector3d f =
              hand ? space->Step(hand->Position(tk), hand->Velocity(tk))
                   : space->Step(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
          if (hand) hand->Render(-f);
        }
        return true;
      },
      &g_stop);
  listening = false;
  if (listener.joinable()) listener.join();

  for (const auto& p : space->Poses()) {
    const nlohmann::json line = {{"object", p.id},
                                 {"pose", {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"yaw", p.yaw}}}};
    std::cout << line.dump() << "\n";
  }
  const nlohmann::json last = {
      {"hand",
       {{"peak_force_n", hand ? hand->peak_force_n() : 0.0},
        {"grasped", grasped ? nlohmann::json(*grasped) : nlohmann::json(nullptr)}}},
      {"loop",
       {{"steps", stats.steps},
        {"rate_hz", stats.rate_hz},
        {"deadline_misses", stats.deadline_misses},
        {"realtime", realtime},
        {"sched_fifo", stats.fifo},
        {"worst_late_ms", stats.worst_late_ms}}},
      {"model",
       {{"scene", space->scene()}, {"version", space->version()}, {"rebuilds", rebuilds}}}};
  std::cout << last.dump() << std::endl;
  return kExitOk;
}
