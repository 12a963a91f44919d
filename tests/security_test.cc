// DDS Security end to end (scripts/security-setup: a test CA, identities and
// signed governance and permissions for the roles service, operator,
// observer, simulator): the real hvd, hvctl and hvsim on loopback, each with
// its own identity through CYCLONEDDS_URI. Label `security`; run alone, so
// that no other test's participants share the domain.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include "server/dds/service_topics.h"
#include "tests/support/process.h"

namespace hv {
namespace {

namespace fs = std::filesystem;
using hv::testing::BinPath;
using hv::testing::ChildProcess;
using hv::testing::RunCommand;

constexpr const char* kDomain = "230";  // the governance covers 0 to 230

class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("hv_security_" + std::to_string(::getpid()));
    const auto r = RunCommand(
        {"/bin/bash", std::string(HV_SOURCE_DIR) + "/scripts/security-setup", dir_.string()}, 60);
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void TearDown() override { daemon_.reset(); }

  // The environment of the next process: loopback, and the role's identity
  // ("" for none).
  static void As(const std::string& role) {
    std::string uri = dds::LoopbackConfigXml();
    if (!role.empty()) uri += ",file://" + (dir_ / (role + ".xml")).string();
    setenv("CYCLONEDDS_URI", uri.c_str(), 1);
  }
  // hvd takes its identity from its own --dds-config (the clients from
  // CYCLONEDDS_URI), so both ways of configuring security are exercised.
  void StartSecureDaemon() {
    As("");
    daemon_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        BinPath("hvd"), "--domain", kDomain, "--store",
        (dir_ / (std::to_string(++stores_) + ".sqlite")).string(), "--dds-config",
        dds::LoopbackConfigXml() + ",file://" + (dir_ / "service.xml").string()});
    As("operator");
    const auto up = Hvctl({"status", "--wait", "30"});
    ASSERT_EQ(up.exit_code, 0) << up.err << daemon_->Stderr();
  }
  static testing::CommandResult Hvctl(std::vector<std::string> args, const char* timeout = "5") {
    std::vector<std::string> argv = {BinPath("hvctl"), "--domain", kDomain, "--timeout", timeout};
    argv.insert(argv.end(), args.begin(), args.end());
    return RunCommand(argv, 120);
  }
  static testing::CommandResult Hvsim(double wait_s) {
    return RunCommand({BinPath("hvsim"), "--domain", kDomain, "--wait", std::to_string(wait_s),
                       "--duration", "0.1"},
                      60);
  }
  static inline fs::path dir_;
  static inline int stores_ = 0;  // a fresh store for each daemon
  std::unique_ptr<ChildProcess> daemon_;
};

TEST_F(SecurityTest, AnOperatorScansAndTheSimulatorAndTheObserverReceiveTheModel) {
  StartSecureDaemon();
  As("operator");
  const auto scan = Hvctl({"scan"}, "30");
  ASSERT_EQ(scan.exit_code, 0) << scan.err;
  for (const char* role : {"simulator", "observer"}) {
    As(role);
    const auto sim = Hvsim(30);
    EXPECT_EQ(sim.exit_code, 0) << role << ": " << sim.err;
    EXPECT_NE(sim.out.find("\"scene\":\"default\",\"version\":1"), std::string::npos)
        << role << ": " << sim.out;
  }
}

TEST_F(SecurityTest, AnObserversPushIsNotDeliveredNorASimulatorsScan) {
  StartSecureDaemon();
  As("observer");
  const auto push = Hvctl({"push", "o1"});
  EXPECT_EQ(push.exit_code, 1);
  EXPECT_NE(push.err.find("rq/hv/commandRequest: Not Allowed By Security"), std::string::npos)
      << push.err;
  As("simulator");
  const auto scan = Hvctl({"scan"});
  EXPECT_EQ(scan.exit_code, 1);
  // The daemon heard only the operator's status request, and stores nothing.
  As("operator");
  EXPECT_EQ(Hvctl({"model", "list"}).out, "");
  const std::string log = daemon_->Stderr();
  EXPECT_EQ(log.find(": push"), std::string::npos) << log;
  EXPECT_EQ(log.find(": scan"), std::string::npos) << log;
}

TEST_F(SecurityTest, AnUnauthenticatedParticipantSeesNothing) {
  StartSecureDaemon();
  As("operator");
  ASSERT_EQ(Hvctl({"scan"}, "30").exit_code, 0);
  As("");
  const auto status = Hvctl({"status", "--wait", "3"});
  EXPECT_EQ(status.exit_code, 3) << status.out;
  const auto sim = Hvsim(3);
  EXPECT_EQ(sim.exit_code, 3) << sim.out << sim.err;
}

// Everything that crosses loopback while `act` runs (needs raw sockets).
class Sniffer {
 public:
  Sniffer() {
    fd_ = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    if (fd_ < 0) return;
    sockaddr_ll at{};
    at.sll_family = AF_PACKET;
    at.sll_protocol = htons(ETH_P_ALL);
    at.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    timeval tv{0, 100000};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    if (bind(fd_, reinterpret_cast<sockaddr*>(&at), sizeof at) != 0) {
      close(fd_);
      fd_ = -1;
    }
  }
  ~Sniffer() {
    if (fd_ >= 0) close(fd_);
  }
  bool ok() const { return fd_ >= 0; }
  template <class F>
  std::string During(F act) {
    std::string seen;
    std::atomic<bool> stop{false};
    std::thread t([&] {
      char buf[65536];
      while (!stop) {
        const ssize_t n = recv(fd_, buf, sizeof buf, 0);
        if (n > 0 && seen.size() < (256u << 20)) seen.append(buf, static_cast<std::size_t>(n));
      }
    });
    act();
    stop = true;
    t.join();
    return seen;
  }

 private:
  int fd_ = -1;
};

TEST_F(SecurityTest, TrafficIsEncrypted) {
  Sniffer sniffer;
  if (!sniffer.ok()) GTEST_SKIP() << "raw sockets are not permitted here (needs CAP_NET_RAW)";
  // What would show in the clear: the requester ids of hvctl, the topic
  // names of discovery, the scene name and node ids of the model.
  auto clear = [](const std::string& bytes) {
    return bytes.find("hvctl-") != std::string::npos ||
           bytes.find("rq/hv/commandRequest") != std::string::npos ||
           bytes.find("\"default\"") != std::string::npos ||
           bytes.find("commandReply") != std::string::npos;
  };
  const std::string secure = sniffer.During([&] {
    StartSecureDaemon();
    As("operator");
    EXPECT_EQ(Hvctl({"scan"}, "30").exit_code, 0);
    daemon_.reset();
  });
  EXPECT_GT(secure.size(), 10000u) << "the sniffer saw the traffic";
  EXPECT_FALSE(clear(secure)) << "plain text on the wire with security on";
  // The same without security: the sniffer does see the plain text.
  const std::string plain = sniffer.During([&] {
    As("");
    daemon_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        BinPath("hvd"), "--domain", kDomain, "--store", (dir_ / "plain.sqlite").string()});
    EXPECT_EQ(Hvctl({"status", "--wait", "30"}).exit_code, 0);
    daemon_.reset();
  });
  EXPECT_TRUE(clear(plain)) << "the check would not have seen plain text";
}

}  // namespace
}  // namespace hv
