// The daemon end to end: the real hvd and hvctl processes on a private
// domain over loopback (CYCLONEDDS_URI), a store in a temporary folder.
// Every started process is killed when the test ends, pass or fail.
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "devices/scene/scene_json.h"
#include "hv_service.h"
#include "server/dds/entity.h"
#include "server/dds/rpc_client.h"
#include "server/dds/service_topics.h"
#include "solver/model/model_json.h"
#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::ChildProcess;
using hv::testing::RunCommand;

class DaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Loopback only, and a domain of this test process's own.
    setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml().c_str(), 1);
    domain_ = std::to_string(hv::testing::ClaimDomain(1, 99));  // dds_model_test: 100..199
    dir_ = fs::temp_directory_path() / ("hv_daemon_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    daemon_.reset();
    fs::remove_all(dir_);
  }
  void StartDaemon(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {BinPath("hvd"), "--domain", domain_, "--store",
                                     (dir_ / "models.sqlite").string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    daemon_ = std::make_unique<ChildProcess>(argv);
    const auto up = Hvctl({"status", "--wait", "20"});
    ASSERT_EQ(up.exit_code, 0) << up.err << daemon_->Stderr();
  }
  testing::CommandResult Hvctl(std::vector<std::string> args, double timeout_s = 120) {
    // 60 s of silence: with 20 s, an explore under ThreadSanitizer on 2 cores
    // ran out of patience in two CI runs.
    std::vector<std::string> argv = {BinPath("hvctl"), "--domain", domain_, "--timeout", "60"};
    argv.insert(argv.end(), args.begin(), args.end());
    return RunCommand(argv, timeout_s);
  }
  std::string domain_;
  fs::path dir_;
  std::unique_ptr<ChildProcess> daemon_;
};

TEST_F(DaemonTest, ExploreOverDdsThenListGetWatchAndAStopThatExitsZero) {
  StartDaemon();
  const auto ex = Hvctl({"explore", "--json"});
  ASSERT_EQ(ex.exit_code, 0) << ex.err;
  const model::Model m = model::ParseModel(ex.out, "explore");
  EXPECT_TRUE(m.complete);
  EXPECT_EQ(m.version, 1);
  EXPECT_NE(ex.err.find("explore done"), std::string::npos) << "progress on stderr";

  const auto list = Hvctl({"model", "list"});
  EXPECT_EQ(list.exit_code, 0);
  EXPECT_EQ(list.out, "default version 1 complete (1 stored)\n");
  const auto get = Hvctl({"model", "get"});
  ASSERT_EQ(get.exit_code, 0) << get.err;
  EXPECT_EQ(model::ParseModel(get.out, "get"), m);

  // A push on request adds to what the exploration learned.
  const model::Arc* before = m.SupportOf("o1");
  ASSERT_NE(before, nullptr);
  const auto push = Hvctl({"push", "o1", "--json"});
  ASSERT_EQ(push.exit_code, 0) << push.err;
  const model::Model pushed = model::ParseModel(push.out, "push");
  EXPECT_EQ(pushed.version, 2);
  EXPECT_EQ(pushed.SupportOf("o1")->pushes.size(), before->pushes.size() + 1);
  const auto unknown = Hvctl({"push", "o9"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("no object \"o9\""), std::string::npos) << unknown.err;

  // A subscriber that joins now gets the latest version at once.
  const auto watch = RunCommand({"/usr/bin/timeout", "-s", "INT", "3", BinPath("hvctl"), "--domain",
                                 domain_, "model", "watch"},
                                10);
  ASSERT_FALSE(watch.out.empty()) << watch.err;
  EXPECT_EQ(model::ParseModel(watch.out.substr(0, watch.out.find('\n')), "watch"), pushed);

  daemon_->Signal(SIGTERM);
  EXPECT_EQ(daemon_->Wait(10), 0) << daemon_->Stderr();
}

TEST_F(DaemonTest, BadRequestsGetClearErrorsAndTheDaemonKeepsServing) {
  StartDaemon();
  const auto missing = Hvctl({"model", "get", "no-such-scene"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("no model of scene \"no-such-scene\""), std::string::npos)
      << missing.err;
  const auto nan = Hvctl({"push", "o1", "--direction", "nan,1"});
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find("--direction"), std::string::npos) << nan.err;
  const auto no_file = Hvctl({"scene", "load", (dir_ / "absent.json").string()});
  EXPECT_EQ(no_file.exit_code, 2) << no_file.err;
  EXPECT_NE(no_file.err.find("absent.json"), std::string::npos) << no_file.err;
  EXPECT_EQ(Hvctl({"status"}).exit_code, 0) << "still serving";
}

TEST_F(DaemonTest, ARestartWithTheSameStoreServesTheSameVersions) {
  StartDaemon();
  ASSERT_EQ(Hvctl({"scan"}).exit_code, 0);
  ASSERT_EQ(Hvctl({"scan"}).exit_code, 0);
  const auto before = Hvctl({"model", "get", "default", "--version", "2"});
  ASSERT_EQ(before.exit_code, 0) << before.err;
  daemon_->Signal(SIGINT);
  ASSERT_EQ(daemon_->Wait(10), 0);
  StartDaemon();
  EXPECT_EQ(Hvctl({"model", "list"}).out, "default version 2 incomplete (2 stored)\n");
  const auto after = Hvctl({"model", "get", "default", "--version", "2"});
  EXPECT_EQ(after.out, before.out);
}

TEST_F(DaemonTest, AMalformedRequestFromTheWireGetsAnInvalidReply) {
  StartDaemon();
  // What a client that skips hvctl's checks could send.
  dds::RpcClient client(std::stoi(domain_));
  dds::Call push;
  push.op = dds::Op::kPush;
  push.object = "o1";
  push.direction = Eigen::Vector2d(std::nan(""), 1.0);
  const auto a = client.Send(push, std::chrono::seconds(20));
  EXPECT_EQ(a.code, dds::Code::kInvalid);
  EXPECT_EQ(a.message, "direction: must be finite and not zero");
  dds::Call nameless;
  nameless.op = dds::Op::kPush;
  EXPECT_EQ(client.Send(nameless, std::chrono::seconds(20)).code, dds::Code::kInvalid);
  dds::Call status;
  EXPECT_EQ(client.Send(status, std::chrono::seconds(20)).code, dds::Code::kOk);
}

// Polls the daemon's state until it contains `text` (about 5 s at most).
bool StateShows(const std::function<testing::CommandResult()>& status, const std::string& text) {
  for (int i = 0; i < 250; ++i) {
    if (status().out.find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(DaemonTest, JobsWaitInTheQueueAndRunInOrderWhileHeartbeatsKeepTheirClients) {
  StartDaemon({"--heartbeat", "0.2"});
  auto status = [&] { return Hvctl({"status"}); };
  ChildProcess first({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "explore"});
  ASSERT_TRUE(StateShows(status, "busy: explore")) << "the explore never started";
  ChildProcess second({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "explore"});
  ASSERT_TRUE(StateShows(status, "; 1 queued")) << status().out;
  // The scan waits two explorations (seconds) with 1 s of patience: only the
  // daemon's heartbeats for queued jobs keep it from giving up.
  ChildProcess third({BinPath("hvctl"), "--domain", domain_, "--timeout", "1", "scan"});
  ASSERT_TRUE(StateShows(status, "; 2 queued")) << status().out;
  EXPECT_EQ(first.Wait(120), 0) << first.Stderr() << "\nhvd:\n" << daemon_->Stderr();
  EXPECT_EQ(second.Wait(120), 0) << second.Stderr() << "\nhvd:\n" << daemon_->Stderr();
  EXPECT_EQ(third.Wait(120), 0) << third.Stderr() << "\nhvd:\n" << daemon_->Stderr();
  EXPECT_NE(third.Stderr().find("queued: 2 job(s) ahead, running explore for "), std::string::npos)
      << third.Stderr();
  // All three were stored, in the order they ran: the scan is the last.
  EXPECT_EQ(Hvctl({"model", "list"}).out, "default version 3 incomplete (3 stored)\n");
  EXPECT_EQ(status().out, "daemon: idle; scene: default\n");
}

TEST_F(DaemonTest, AFullQueueRefusesAndSigtermAnswersTheRunningAndTheQueuedJob) {
  StartDaemon({"--queue-limit", "1"});
  auto status = [&] { return Hvctl({"status"}); };
  ChildProcess explore({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "explore"});
  ASSERT_TRUE(StateShows(status, "busy: explore")) << "the explore never started";
  ChildProcess queued({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "scan"});
  ASSERT_TRUE(StateShows(status, "; 1 queued")) << status().out;
  const auto refused = Hvctl({"scan"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("busy: scan refused: the job queue is full (1 waiting behind explore"),
            std::string::npos)
      << refused.err;
  // Stopping the daemon cancels the job and answers the queued one; neither
  // client hangs.
  daemon_->Signal(SIGTERM);
  EXPECT_EQ(daemon_->Wait(20), 0) << daemon_->Stderr();
  EXPECT_EQ(explore.Wait(20), 1) << explore.Stderr();
  EXPECT_NE(explore.Stderr().find("cancelled: explore cancelled"), std::string::npos)
      << explore.Stderr();
  EXPECT_EQ(queued.Wait(20), 1) << queued.Stderr();
  EXPECT_NE(queued.Stderr().find("scan cancelled: hvd stopped before it ran"), std::string::npos)
      << queued.Stderr();
}

TEST_F(DaemonTest, CtrlCOnHvctlCancelsItsJobAndHvctlCancelStopsAnyJob) {
  // With JSON logs and fast heartbeats.
  StartDaemon({"--log-format", "json", "--heartbeat", "0.2"});
  auto status = [&] { return Hvctl({"status"}); };
  ChildProcess explore({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "explore"});
  ASSERT_TRUE(StateShows(status, "busy: explore"));
  explore.Signal(SIGINT);
  EXPECT_EQ(explore.Wait(20), 1) << explore.Stderr();
  EXPECT_NE(explore.Stderr().find("cancelled: explore cancelled"), std::string::npos)
      << explore.Stderr();
  EXPECT_TRUE(StateShows(status, "idle"));

  ChildProcess scan({BinPath("hvctl"), "--domain", domain_, "--timeout", "20", "scan"});
  ASSERT_TRUE(StateShows(status, "busy: scan"));
  const auto cancel = Hvctl({"cancel"});
  EXPECT_EQ(cancel.exit_code, 0) << cancel.err;
  EXPECT_NE(cancel.out.find("cancelling scan for "), std::string::npos) << cancel.out;
  EXPECT_EQ(scan.Wait(20), 1) << scan.Stderr();
  const auto nothing = Hvctl({"cancel"});
  EXPECT_EQ(nothing.exit_code, 1);
  EXPECT_NE(nothing.err.find("no job is running or queued"), std::string::npos) << nothing.err;
  EXPECT_EQ(Hvctl({"model", "list"}).out, "") << "a cancelled job stores nothing";

  daemon_->Signal(SIGTERM);
  ASSERT_EQ(daemon_->Wait(20), 0);
  // Every log line is one JSON object with time, level and message.
  std::istringstream log(daemon_->Stderr());
  int lines = 0;
  for (std::string line; std::getline(log, line); ++lines) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(j.is_object()) << line;
    EXPECT_TRUE(j.contains("time") && j.contains("level") && j.contains("msg")) << line;
    EXPECT_EQ(j.value("program", ""), "hvd");
  }
  EXPECT_GE(lines, 5);
}

TEST_F(DaemonTest, AFailingDeviceIsReportedAndTheDaemonKeepsServing) {
  StartDaemon();
  scene::Scene broken = scene::DefaultScene();
  broken.devices.faults.range_sensor_timeout = true;
  const fs::path file = dir_ / "broken-sensor.json";
  std::ofstream(file) << scene::SceneToJsonText(broken);
  ASSERT_EQ(Hvctl({"scene", "load", file.string()}).exit_code, 0);
  const auto scan = Hvctl({"scan"});
  EXPECT_EQ(scan.exit_code, 1);
  EXPECT_NE(scan.err.find("range sensor"), std::string::npos) << scan.err;
  EXPECT_EQ(Hvctl({"status"}).exit_code, 0);
  // A working scene again: the same daemon scans it.
  const fs::path good = dir_ / "good.json";
  std::ofstream(good) << scene::SceneToJsonText(scene::DefaultScene());
  ASSERT_EQ(Hvctl({"scene", "load", good.string()}).exit_code, 0);
  EXPECT_EQ(Hvctl({"scan"}).exit_code, 0);
}

TEST_F(DaemonTest, SigkillDuringAJobLosesNoVersionAndItsWaitingClientHearsItWasInterrupted) {
  StartDaemon();
  ASSERT_EQ(Hvctl({"scan"}).exit_code, 0);
  const auto before = Hvctl({"model", "get", "--version", "1"});
  ASSERT_EQ(before.exit_code, 0);
  ChildProcess explore({BinPath("hvctl"), "--domain", domain_, "--timeout", "30", "explore"});
  ASSERT_TRUE(StateShows([&] { return Hvctl({"status"}); }, "busy: explore"));
  daemon_->Signal(SIGKILL);
  daemon_->Wait(10);
  // A new daemon on the same store: the waiting client gets an error reply,
  // not a hang, and every stored version is intact.
  StartDaemon();
  EXPECT_EQ(explore.Wait(40), 1) << explore.Stderr() << "\nthe new daemon:\n" << daemon_->Stderr();
  EXPECT_NE(explore.Stderr().find("failed: interrupted: hvd stopped while this explore ran"),
            std::string::npos)
      << explore.Stderr();
  EXPECT_EQ(Hvctl({"model", "list"}).out, "default version 1 incomplete (1 stored)\n");
  EXPECT_EQ(Hvctl({"model", "get", "--version", "1"}).out, before.out);
  EXPECT_NE(Hvctl({"status"}).out.find("interrupted before this start: explore for hvctl-"),
            std::string::npos);
  // The daemon serves on: a new job runs and is stored as the next version.
  EXPECT_EQ(Hvctl({"scan"}).exit_code, 0);
  EXPECT_EQ(Hvctl({"model", "list"}).out, "default version 2 incomplete (2 stored)\n");
}

// Waits until `text` shows in a process's stderr (about 20 s at most).
bool StderrShows(const ChildProcess& p, const std::string& text) {
  for (int i = 0; i < 1000; ++i) {
    if (p.Stderr().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

TEST_F(DaemonTest, ThreeSimulatorsJoinLateRunTheSameVersionAndRebuildOnANewOne) {
  StartDaemon();
  const auto explore = Hvctl({"explore"});
  ASSERT_EQ(explore.exit_code, 0) << explore.err << "\nhvd:\n" << daemon_->Stderr();
  // They join after version 1 was published, and get it at once.
  std::vector<std::unique_ptr<ChildProcess>> sims;
  for (int i = 0; i < 3; ++i)
    sims.push_back(std::make_unique<ChildProcess>(std::vector<std::string>{
        BinPath("hvsim"), "--domain", domain_, "--duration", "0", "--realtime"}));
  for (auto& sim : sims) ASSERT_TRUE(StderrShows(*sim, "default version 1: ")) << sim->Stderr();
  // A push stores version 2: every simulator builds it beside its loop.
  ASSERT_EQ(Hvctl({"push", "o1"}).exit_code, 0);
  for (auto& sim : sims) EXPECT_TRUE(StderrShows(*sim, "rebuilt on version 2")) << sim->Stderr();
  for (auto& sim : sims) {
    sim->Signal(SIGINT);
    ASSERT_EQ(sim->Wait(20), 0) << sim->Stderr();
    std::istringstream out(sim->Stdout());
    std::string line, last;
    int objects = 0;
    while (std::getline(out, line)) {
      if (line.find("\"object\"") != std::string::npos) ++objects;
      last = line;
    }
    const auto j = nlohmann::json::parse(last);
    EXPECT_EQ(j["model"]["version"], 2);
    EXPECT_EQ(j["model"]["rebuilds"], 1);
    EXPECT_GE(objects, 2);
    // Paced to the clock at 1 kHz: never faster, and slower only by what its
    // deadline misses lost, each at most the worst lateness (how many it
    // misses on a loaded machine is a benchmark's business: one 24 ms stall
    // in a 0.35 s run reads 937 Hz).
    const auto& loop = j["loop"];
    const double steps = loop["steps"].get<double>();
    const double lost_s =
        loop["deadline_misses"].get<double>() * loop["worst_late_ms"].get<double>() / 1e3;
    EXPECT_LT(loop["rate_hz"].get<double>(), 1050.0) << last;
    EXPECT_GT(loop["rate_hz"].get<double>(), 0.95 * steps / (steps / 1000.0 + lost_s)) << last;
  }
}

TEST_F(DaemonTest, RawDataAndDeviceStatusArePublishedForWhoeverWantsThem) {
  StartDaemon();
  dds::Entity participant(dds_create_participant(std::stoi(domain_), nullptr, nullptr),
                          "participant");
  const dds_entity_t p = participant.get();
  dds::Entity image_topic = dds::CreateTopic(p, dds::Channel::kRangeImage);
  dds::Entity frame_topic = dds::CreateTopic(p, dds::Channel::kCameraFrame);
  dds::Entity status_topic = dds::CreateTopic(p, dds::Channel::kDeviceStatus);
  dds::Entity images = dds::CreateReader(p, image_topic, dds::Channel::kRangeImage);
  dds::Entity frames = dds::CreateReader(p, frame_topic, dds::Channel::kCameraFrame);
  dds::Entity status = dds::CreateReader(p, status_topic, dds::Channel::kDeviceStatus);
  // The daemon's writers must know these readers before the scan writes.
  for (int i = 0; i < 500; ++i) {
    dds_subscription_matched_status_t a, b;
    dds_get_subscription_matched_status(images.get(), &a);
    dds_get_subscription_matched_status(frames.get(), &b);
    if (a.current_count > 0 && b.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(Hvctl({"scan"}).exit_code, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  auto take_one = [](dds_entity_t reader, auto check) {
    void* s[1] = {nullptr};
    dds_sample_info_t info[1];
    int n = 0;
    while (dds_take(reader, s, info, 1, 1) > 0) {
      if (info[0].valid_data) check(s[0]), ++n;
      dds_return_loan(reader, s, 1);
    }
    return n;
  };
  EXPECT_GE(take_one(images.get(),
                     [](void* v) {
                       const auto* m = static_cast<const hv_msg_RangeImage*>(v);
                       EXPECT_EQ(m->depth_m._length,
                                 static_cast<uint32_t>(m->intrinsics.width) *
                                     static_cast<uint32_t>(m->intrinsics.height));
                       EXPECT_GT(m->intrinsics.fx, 0);
                     }),
            1);
  EXPECT_GE(take_one(frames.get(),
                     [](void* v) {
                       const auto* m = static_cast<const hv_msg_CameraFrame*>(v);
                       EXPECT_EQ(m->grey._length, 1280u * 960u);
                     }),
            1);
  int range_ok = 0;
  take_one(status.get(), [&](void* v) {
    const auto* m = static_cast<const hv_msg_DeviceStatus*>(v);
    if (std::string(m->device) == "range_sensor" && m->ok && m->calls >= 5) ++range_ok;
  });
  EXPECT_EQ(range_ok, 1) << "the range sensor's status after five views";
}

TEST(DaemonAbsentTest, NoDaemonIsExit3) {
  setenv("CYCLONEDDS_URI", dds::LoopbackConfigXml().c_str(), 1);
  const auto r = RunCommand({BinPath("hvctl"), "--domain", "229", "--timeout", "1", "status"}, 20);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("no daemon answered"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace hv
