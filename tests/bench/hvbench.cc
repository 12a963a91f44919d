// hvbench: the project's benchmarks. Each prints name=value lines (units in
// the name) and ends with its headline figure.
//   hvbench capture [--quick]  one 512 x 242 range image of desk.json (goal < 5 ms), and a
//                              camera frame
//   hvbench push [--quick]     push simulation speed against real time (goal >= 20)
//   hvbench carve [--quick]    carving the desk's five views, beside OctoMap (goal >= 100x)
//   hvbench explore [--quick]  the whole exploration of desk.json, emulated devices
//                              included (goal <= 2 s), and the robot time it stands for
//   hvbench rpc [--quick]      request/reply round trip with a real hvd process, beside
//                              ddsperf's ping-pong in the same run (goal: ratio <= 2)
//   hvbench fanout [--quick]   the delay until 8 subscriber processes all have a new
//                              version of the explored desk model (goal: p99 < 10 ms)
//   hvbench load [--quick]     8 clients sending status, model list and model get to a real
//                              hvd while it explores desk.json: no reply lost, latency p50 and
//                              p99 per half of the run, the daemon's memory over the run
//   hvbench sim [--quick]      the virtual space of the explored desk with a hand dragging an
//                              object: steps per second against the 1 kHz haptic rate (goal
//                              >= 20), beside Runge-Kutta-Merson at 1e-4, and the deadline
//                              misses of a real-time run (60 s; goal < 0.1%)

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include <octomap/octomap.h>

#include "clients/sim/haptic_loop.h"
#include "clients/sim/haptic_script.h"
#include "clients/sim/virtual_space.h"
#include "devices/camera/camera.h"
#include "devices/physics/tabletop_physics.h"
#include "devices/range_sensor/range_sensor.h"
#include "devices/rig/emulated_rig.h"
#include "devices/scene/scene_json.h"
#include "hv_model.h"
#include "server/dds/entity.h"
#include "server/dds/model_codec.h"
#include "server/dds/rpc_client.h"
#include "server/dds/service_topics.h"
#include "server/jobs/explore_job.h"
#include "solver/carve/volume.h"
#include "solver/model/model_json.h"
#include "solver/observe/viewpoints.h"
#include "tests/support/process.h"

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(p * (v.size() - 1))];
}

hv::scene::Scene Desk() {
  return hv::scene::LoadSceneFile(std::string(HV_SHARED_DIR) + "/scenes/desk.json");
}

int Capture(bool quick) {
  const hv::scene::Scene scene = Desk();
  const hv::world::Snapshot world = hv::world::SnapshotAtRest(scene);
  hv::devices::EmulatedRangeSensor sensor([&] { return world; }, scene.devices.range_sensor,
                                          scene.Seed());
  const int n = quick ? 10 : 50;
  std::vector<double> ms;
  for (const char* view : {"top", "front", "rear", "left", "right"}) {
    const auto pose = *hv::devices::StandardViewpoint(view);
    for (int i = 0; i < n; ++i) {
      const auto t0 = Clock::now();
      const auto r = sensor.Capture(pose);
      ms.push_back(1e3 * Seconds(t0, Clock::now()));
      if (!r.ok()) return 1;
    }
  }
  hv::devices::EmulatedCamera camera([&] { return world; }, scene.devices.camera, scene.Seed());
  std::vector<double> cam_ms;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const auto f = camera.Capture();
    cam_ms.push_back(1e3 * Seconds(t0, Clock::now()));
    if (!f.ok()) return 1;
  }
  std::printf("camera_frame_pixels=%d\n", scene.devices.camera.width * scene.devices.camera.height);
  std::printf("camera_frame_ms=%.3f\n", Percentile(cam_ms, 0.5));
  std::printf("capture_pixels=%d\n",
              scene.devices.range_sensor.width * scene.devices.range_sensor.height);
  std::printf("capture_samples=%zu\n", ms.size());
  std::printf("capture_p90_ms=%.3f\n", Percentile(ms, 0.9));
  std::printf("capture_ms=%.3f\n", Percentile(ms, 0.5));
  return 0;
}

int Push(bool quick) {
  const hv::scene::Scene scene = Desk();
  // Pushes a person would make on the desk: the book off-centre, the drawer
  // along and across its rail, a brick into its neighbour, the cup's rim.
  struct Case {
    const char* name;
    Eigen::Vector3d start;
    Eigen::Vector2d dir;
  };
  const std::vector<Case> cases = {
      {"book", {-0.1, -0.01, 0.032}, {1, 0}},         {"drawer_along", {0.05, 0.12, 0.035}, {1, 0}},
      {"drawer_across", {0.15, 0.03, 0.035}, {0, 1}}, {"brick", {-0.3, -0.2, 0.025}, {1, 0}},
      {"cup_rim", {-0.025, -0.02, 0.06}, {0, 1}},
  };
  double simulated = 0, wall = 0, robot = 0;
  const int rounds = quick ? 1 : 3;
  for (int r = 0; r < rounds; ++r) {
    for (const auto& c : cases) {
      hv::physics::TabletopPhysics physics(scene);
      hv::physics::PushCommand cmd;
      cmd.start = c.start;
      cmd.direction = c.dir;
      const auto t0 = Clock::now();
      const auto out = physics.Push(cmd);
      const double w = Seconds(t0, Clock::now());
      if (!out.ok()) {
        std::fprintf(stderr, "push %s failed: %s\n", c.name, out.error.c_str());
        return 1;
      }
      if (r == 0) {
        std::printf(
            "push_%s_wall_ms=%.1f push_%s_simulated_s=%.3f push_%s_peak_force_n=%.2f "
            "push_%s_blocked=%d\n",
            c.name, 1e3 * w, c.name, out.value->simulated_s, c.name, out.value->peak_force_n,
            c.name, out.value->blocked ? 1 : 0);
      }
      simulated += out.value->simulated_s;
      robot += out.value->duration_s;
      wall += w;
    }
  }
  std::printf("push_simulated_s=%.3f\n", simulated);
  std::printf("push_robot_s=%.3f\n", robot);
  std::printf("push_wall_s=%.3f\n", wall);
  std::printf("push_vs_realtime=%.1f\n", simulated / wall);
  return 0;
}

int Carve(bool quick) {
  const hv::scene::Scene scene = Desk();
  hv::devices::EmulatedRig rig(scene);
  // The same five views the scan takes.
  std::vector<hv::RangeImage> views;
  views.push_back(*rig.range_sensor().Capture(hv::LookAt({0, 0, 0.8}, {0, 0, 0})).value);
  const auto plan = hv::observe::PlanViewpoints(views[0]);
  if (!plan.ok()) return 1;
  for (const auto& pose : plan.value->sides)
    views.push_back(*rig.range_sensor().Capture(pose).value);
  std::vector<const hv::RangeImage*> ptrs;
  for (const auto& v : views) ptrs.push_back(&v);
  const hv::carve::VolumeOptions options;

  const int rounds = quick ? 3 : 10;
  std::vector<double> ours;
  std::size_t memory = 0, body = 0;
  for (int r = 0; r < rounds; ++r) {
    const auto t0 = Clock::now();
    const auto vol = hv::carve::CarveVolume(ptrs, options);
    ours.push_back(1e3 * Seconds(t0, Clock::now()));
    if (!vol.ok()) return 1;
    memory = vol.value->memory_bytes();
    body =
        vol.value->Count(hv::carve::Label::kBody) + vol.value->Count(hv::carve::Label::kConvexEdge);
  }
  // OctoMap: each view's returns as a point cloud from its sensor origin,
  // with ray casting of the free space, at the same resolution.
  const auto t0 = Clock::now();
  octomap::OcTree tree(options.voxel_m);
  std::size_t points = 0;
  for (const auto& v : views) {
    octomap::Pointcloud cloud;
    for (int row = 0; row < v.intrinsics.height; ++row)
      for (int u = 0; u < v.intrinsics.width; ++u)
        if (v.HasReturn(u, row)) {
          const Eigen::Vector3d p = v.WorldPoint(u, row);
          cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z()));
        }
    points += cloud.size();
    const Eigen::Vector3d o = v.world_T_sensor.translation();
    tree.insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()));
  }
  const double octomap_ms = 1e3 * Seconds(t0, Clock::now());
  const double carve_ms = Percentile(ours, 0.5);
  std::printf("carve_views=%zu carve_points=%zu voxel_mm=%.3f\n", views.size(), points,
              1e3 * options.voxel_m);
  std::printf("carve_body_voxels=%zu carve_memory_bytes=%zu\n", body, memory);
  std::printf("octomap_nodes=%zu octomap_memory_bytes=%zu\n", tree.size(), tree.memoryUsage());
  std::printf("carve_ms=%.2f\noctomap_ms=%.1f\n", carve_ms, octomap_ms);
  std::printf("carve_vs_octomap=%.1f\n", octomap_ms / carve_ms);
  return 0;
}

int Explore(bool quick) {
  const hv::scene::Scene scene = Desk();
  const int rounds = quick ? 1 : 3;
  std::vector<double> wall;
  hv::jobs::ExploreTimings t;
  for (int r = 0; r < rounds; ++r) {
    hv::devices::EmulatedRig rig(scene);
    const auto t0 = Clock::now();
    const auto out =
        hv::jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, scene.name);
    wall.push_back(Seconds(t0, Clock::now()));
    if (!out.ok()) {
      std::fprintf(stderr, "explore failed: %s\n", out.error.c_str());
      return 1;
    }
    if (r == 0) {
      t = out.value->timings;
      std::printf("explore_pushes=%zu\nexplore_complete=%d\n", out.value->pushes.size(),
                  out.value->model.complete ? 1 : 0);
      std::printf("explore_robot_time_s=%.1f\n", rig.robot_time_s());
      std::printf(
          "explore_scan_s=%.3f\nexplore_plan_s=%.3f\nexplore_camera_s=%.3f\nexplore_physics_s=%."
          "3f\n"
          "explore_track_s=%.3f\nexplore_learn_s=%.3f\n",
          t.scan_s, t.plan_s, t.camera_s, t.push_s, t.track_s, t.learn_s);
      // (within explore_learn_s)
      std::printf("explore_look_under_s=%.3f\nexplore_looks_under=%d\n", t.look_under_s,
                  out.value->looks_under);
    }
  }
  std::sort(wall.begin(), wall.end());
  std::printf("explore_desk_s=%.3f\n", wall[wall.size() / 2]);
  return 0;
}

// ddsperf's median latency (half a round trip, us) from its last report line.
std::optional<double> DdsperfMedianUs(int domain, double seconds) {
  const std::string d = std::to_string(domain);
  hv::testing::ChildProcess pong({"/usr/bin/ddsperf", "-i", d, "pong"});
  const auto ping = hv::testing::RunCommand(
      {"/usr/bin/ddsperf", "-i", d, "-D", std::to_string(static_cast<int>(seconds)), "ping"},
      seconds + 10);
  std::optional<double> last;
  const std::regex median(R"( 50% ([0-9.]+)us)");
  std::istringstream lines(ping.out + ping.err);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, median)) last = std::stod(m[1]);
  }
  return last;
}

int Rpc(bool quick) {
  setenv("CYCLONEDDS_URI", hv::dds::LoopbackConfigXml().c_str(), 1);
  const int domain = hv::testing::ClaimDomain(200, 29);
  const auto store = std::filesystem::temp_directory_path() /
                     ("hvbench_rpc_" + std::to_string(::getpid()) + ".sqlite");
  hv::testing::ChildProcess hvd({hv::testing::BinPath("hvd"), "--domain", std::to_string(domain),
                                 "--store", store.string(), "--log-level", "warn"});
  hv::dds::RpcClient client(domain);
  hv::dds::Call status;
  if (client.Send(status, std::chrono::seconds(20)).code != hv::dds::Code::kOk) {
    std::fprintf(stderr, "hvbench rpc: hvd did not answer\n");
    return 1;
  }
  const int n = quick ? 300 : 3000;
  std::vector<double> us;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const auto a = client.Send(status, std::chrono::seconds(5));
    us.push_back(1e6 * Seconds(t0, Clock::now()));
    if (a.code != hv::dds::Code::kOk) {
      std::fprintf(stderr, "hvbench rpc: %s\n", a.message.c_str());
      return 1;
    }
  }
  hvd.Signal(SIGTERM);
  hvd.Wait(10);
  std::filesystem::remove(store);
  const double p50 = Percentile(us, 0.5), p99 = Percentile(us, 0.99);
  std::printf("rpc_requests=%d\nrpc_p50_us=%.1f\nrpc_p99_us=%.1f\n", n, p50, p99);
  const auto half = DdsperfMedianUs(domain + 1, quick ? 2 : 5);
  if (!half) {
    std::fprintf(stderr, "hvbench rpc: no latency line from ddsperf\n");
    return 1;
  }
  std::printf("ddsperf_half_round_trip_p50_us=%.1f\nddsperf_round_trip_p50_us=%.1f\n", *half,
              2 * *half);
  std::printf("rpc_vs_ddsperf=%.2f\n", p50 / (2 * *half));
  return 0;
}

std::int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// A subscriber process: prints "version receive_ns" for each model it takes
// until it has seen `last`.
[[noreturn]] void Subscriber(int domain, std::int64_t last, int out_fd) {
  using hv::dds::Entity;
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant");
  Entity topic = hv::dds::CreateTopic(participant.get(), hv::dds::Channel::kModel);
  Entity reader = hv::dds::CreateReader(participant.get(), topic, hv::dds::Channel::kModel);
  Entity ws(dds_create_waitset(participant.get()), "waitset");
  dds_waitset_attach(ws.get(), dds_create_readcondition(reader.get(), DDS_ANY_STATE), 0);
  FILE* out = fdopen(out_fd, "w");
  const auto give_up = Clock::now() + std::chrono::seconds(60);
  for (std::int64_t seen = 0; seen < last && Clock::now() < give_up;) {
    dds_waitset_wait(ws.get(), nullptr, 0, DDS_MSECS(100));
    void* s[1] = {nullptr};
    dds_sample_info_t info[1];
    while (dds_take(reader.get(), s, info, 1, 1) > 0) {
      const std::int64_t now = MonotonicNs();
      if (info[0].valid_data) {
        seen = static_cast<const hv_msg_Model*>(s[0])->version;
        std::fprintf(out, "%lld %lld\n", static_cast<long long>(seen), static_cast<long long>(now));
      }
      dds_return_loan(reader.get(), s, 1);
    }
  }
  std::fclose(out);
  _exit(0);
}

int Fanout(bool quick) {
  setenv("CYCLONEDDS_URI", hv::dds::LoopbackConfigXml().c_str(), 1);
  const int domain = hv::testing::ClaimDomain(200, 29);
  const int subscribers = 8, versions = quick ? 30 : 200;
  // The subscribers first, before this process touches DDS.
  std::vector<pid_t> pids;
  std::vector<int> fds;
  for (int i = 0; i < subscribers; ++i) {
    int p[2];
    if (pipe(p) != 0) return 1;
    const pid_t pid = fork();
    if (pid == 0) {
      close(p[0]);
      Subscriber(domain, versions, p[1]);
    }
    close(p[1]);
    pids.push_back(pid);
    fds.push_back(p[0]);
  }
  // What the daemon would publish: the explored desk.
  const hv::scene::Scene scene = Desk();
  hv::devices::EmulatedRig rig(scene);
  const auto explored =
      hv::jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, scene.name);
  if (!explored.ok()) return 1;
  hv::model::Model m = explored.value->model;
  using hv::dds::Entity;
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "participant");
  Entity topic = hv::dds::CreateTopic(participant.get(), hv::dds::Channel::kModel);
  Entity writer = hv::dds::CreateWriter(participant.get(), topic, hv::dds::Channel::kModel);
  for (const auto give_up = Clock::now() + std::chrono::seconds(20);;) {
    dds_publication_matched_status_t st;
    dds_get_publication_matched_status(writer.get(), &st);
    if (st.current_count >= static_cast<uint32_t>(subscribers)) break;
    if (Clock::now() > give_up) {
      std::fprintf(stderr, "hvbench fanout: only %u subscribers matched\n", st.current_count);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::vector<std::int64_t> written(versions + 1);
  for (int v = 1; v <= versions; ++v) {
    m.version = v;
    hv::dds::IdlModel msg;
    hv::dds::ToIdl(m, &msg);
    written[v] = MonotonicNs();
    hv::dds::Check(dds_write(writer.get(), msg.get()), "dds_write");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Each version's delay: until the last subscriber had it.
  std::vector<std::int64_t> last_seen(versions + 1, 0);
  std::vector<int> got(versions + 1, 0);
  for (std::size_t i = 0; i < fds.size(); ++i) {
    FILE* in = fdopen(fds[i], "r");
    long long v = 0, t = 0;
    while (std::fscanf(in, "%lld %lld", &v, &t) == 2)
      if (v >= 1 && v <= versions) last_seen[v] = std::max<std::int64_t>(last_seen[v], t), ++got[v];
    std::fclose(in);
    waitpid(pids[i], nullptr, 0);
  }
  std::vector<double> ms;
  for (int v = 1; v <= versions; ++v)
    if (got[v] == subscribers) ms.push_back(1e-6 * (last_seen[v] - written[v]));
  if (ms.empty()) return 1;
  std::printf("fanout_subscribers=%d\nfanout_versions=%d\nfanout_versions_seen_by_all=%zu\n",
              subscribers, versions, ms.size());
  std::printf("fanout_model_bytes_json=%zu\n", hv::model::ModelToJsonText(m, -1).size());
  std::printf("fanout_p50_ms=%.3f\nfanout_p99_ms=%.3f\n", Percentile(ms, 0.5),
              Percentile(ms, 0.99));
  return 0;
}

}  // namespace

// Resident memory of a process, MB (/proc/PID/status VmRSS).
double RssMb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return 0.0;
}

int Load(bool quick) {
  setenv("CYCLONEDDS_URI", hv::dds::LoopbackConfigXml().c_str(), 1);
  const int domain = 200 + (::getpid() + 13) % 30;
  const auto store = std::filesystem::temp_directory_path() /
                     ("hvbench_load_" + std::to_string(::getpid()) + ".sqlite");
  const std::string scene = std::string(HV_SHARED_DIR) + "/scenes/desk.json";
  hv::testing::ChildProcess hvd({hv::testing::BinPath("hvd"), "--domain", std::to_string(domain),
                                 "--store", store.string(), "--scene", scene, "--log-level",
                                 "warn"});
  const pid_t hvd_pid = hvd.pid();
  {
    hv::dds::RpcClient probe(domain);
    if (probe.Send({}, std::chrono::seconds(20)).code != hv::dds::Code::kOk) {
      std::fprintf(stderr, "hvbench load: hvd did not answer\n");
      return 1;
    }
  }
  const int clients = 8, at_least = quick ? 100 : 500;
  const int explores = quick ? 1 : 6;
  std::vector<double> rss_after;  // the daemon's memory after each explore
  std::atomic<bool> exploring{true};
  std::vector<double> rss;
  std::atomic<bool> sampling{true};
  std::thread sampler([&] {
    while (sampling) {
      rss.push_back(RssMb(hvd_pid));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  double explore_s = 0;
  int explores_ok = 0;
  std::thread explorer([&] {
    hv::dds::RpcClient c(domain);
    hv::dds::Call call;
    call.op = hv::dds::Op::kExplore;
    const auto t0 = Clock::now();
    for (int i = 0; i < explores; ++i) {
      if (c.Send(call, std::chrono::seconds(30), true).code == hv::dds::Code::kOk) ++explores_ok;
      rss_after.push_back(RssMb(hvd_pid));
    }
    explore_s = Seconds(t0, Clock::now());
    exploring = false;
  });
  struct Tally {
    std::vector<std::pair<double, double>> us;  // (time since start, latency)
    int sent = 0, answered = 0;
  };
  std::vector<Tally> tallies(clients);
  const auto start = Clock::now();
  std::vector<std::thread> threads;
  for (int k = 0; k < clients; ++k) {
    threads.emplace_back([&, k] {
      hv::dds::RpcClient c(domain);
      Tally& t = tallies[k];
      for (int i = 0; exploring || i < at_least; ++i) {
        hv::dds::Call call;
        call.op = i % 3 == 0   ? hv::dds::Op::kStatus
                  : i % 3 == 1 ? hv::dds::Op::kModelList
                               : hv::dds::Op::kModelGet;
        const auto t0 = Clock::now();
        const auto a = c.Send(call, std::chrono::seconds(5));
        ++t.sent;
        // A model get before the first model is stored is a NOT_FOUND: still an answer.
        if (a.code == hv::dds::Code::kOk || a.code == hv::dds::Code::kNotFound) ++t.answered;
        t.us.push_back({Seconds(start, t0), 1e6 * Seconds(t0, Clock::now())});
      }
    });
  }
  for (auto& th : threads) th.join();
  explorer.join();
  const double run_s = Seconds(start, Clock::now());
  sampling = false;
  sampler.join();
  hvd.Signal(SIGTERM);
  hvd.Wait(10);
  std::filesystem::remove(store);
  std::vector<double> all, first, second;
  int sent = 0, answered = 0;
  for (const auto& t : tallies) {
    sent += t.sent;
    answered += t.answered;
    for (const auto& [at, us] : t.us) {
      all.push_back(us);
      (at < run_s / 2 ? first : second).push_back(us);
    }
  }
  std::printf("load_clients=%d\nload_explores=%d\nload_explores_ok=%d\nload_explore_s=%.2f\n",
              clients, explores, explores_ok, explore_s);
  std::printf("load_requests=%d\nload_answered=%d\nload_lost=%d\nload_requests_per_s=%.0f\n", sent,
              answered, sent - answered, sent / run_s);
  std::printf("load_p50_us=%.1f\nload_p99_first_half_us=%.1f\nload_p99_second_half_us=%.1f\n",
              Percentile(all, 0.5), Percentile(first, 0.99), Percentile(second, 0.99));
  std::printf(
      "load_daemon_rss_mb_start=%.1f\nload_daemon_rss_mb_peak=%.1f\n"
      "load_daemon_rss_mb_end=%.1f\n",
      rss.empty() ? 0.0 : rss.front(),
      rss.empty() ? 0.0 : *std::max_element(rss.begin(), rss.end()),
      rss.empty() ? 0.0 : rss.back());
  std::printf("load_daemon_rss_mb_after_each_explore=");
  for (std::size_t i = 0; i < rss_after.size(); ++i)
    std::printf("%s%.1f", i ? "," : "", rss_after[i]);
  std::printf("\nload_p99_us=%.1f\n", Percentile(all, 0.99));
  return sent == answered && explores_ok == explores ? 0 : 1;
}

int Sim(bool quick) {
  const hv::scene::Scene scene = Desk();
  hv::devices::EmulatedRig rig(scene);
  const auto explored =
      hv::jobs::RunExplore({rig.range_sensor(), rig.camera(), rig.manipulator()}, scene.name);
  if (!explored.ok()) throw std::runtime_error(explored.error);
  const hv::model::Model& m = explored.value->model;
  // The hand drags a free object to and fro, 10 cm every 2.5 s, at half its height.
  const hv::model::Node* held = nullptr;
  for (const auto& a : m.arcs)
    if (a.kind == hv::model::ArcKind::kSupport && a.constraint.type == hv::ConstraintType::kFree)
      held = m.FindNode(a.child);
  if (!held) throw std::runtime_error("the explored desk has no free object");
  const Eigen::Vector3d at(held->centroid.x(), held->centroid.y(),
                           0.5 * (held->bbox_min.z() + held->top_height));
  hv::sim::HapticScript script;
  script.grasp_at = at;
  for (int k = 0; k <= 100; ++k)
    script.path.push_back({2.5 * k, at + Eigen::Vector3d(k % 2 ? 0.1 : 0.0, 0, 0)});
  auto run = [&](hv::sim::Integrator integrator, const hv::sim::LoopOptions& o) {
    hv::sim::VirtualSpace space(m, 0.001, {}, integrator);
    hv::sim::ScriptedHand hand(script);
    space.Grasp(script.grasp_at, {script.stiffness_n_m, script.damping_ns_m});
    const auto stats = hv::sim::RunLoop(o, [&](std::int64_t, double t) {
      hand.Render(-space.Step(hand.Position(t), hand.Velocity(t)));
      return true;
    });
    return std::make_pair(stats, space.bodies().size());
  };
  hv::sim::LoopOptions fast;
  fast.duration_s = quick ? 5.0 : 30.0;
  const auto [euler, bodies] = run(hv::sim::Integrator::kSemiExplicitEuler, fast);
  hv::sim::LoopOptions fast_rkm;
  fast_rkm.duration_s = quick ? 0.5 : 3.0;
  const auto rkm = run(hv::sim::Integrator::kRungeKuttaMerson, fast_rkm).first;
  // Real time as a haptic station runs it, on a core of its own: sleep at most
  // 100 us per tick and spin the rest (a virtual CPU that halts wakes late).
  hv::sim::LoopOptions realtime;
  realtime.realtime = true;
  realtime.spin_us = 900;
  realtime.duration_s = quick ? 5.0 : 60.0;
  const auto rt = run(hv::sim::Integrator::kSemiExplicitEuler, realtime).first;
  // And as hvsim does by default, sharing its core: sleep until 150 us before.
  hv::sim::LoopOptions shared = realtime;
  shared.spin_us = hv::sim::LoopOptions{}.spin_us;
  shared.duration_s = quick ? 2.0 : 20.0;
  const auto rt_shared = run(hv::sim::Integrator::kSemiExplicitEuler, shared).first;
  std::printf("sim_bodies=%zu\nsim_held=%s\n", bodies, held->id.c_str());
  std::printf("sim_semi_explicit_euler_1ms_steps_per_s=%.0f\n", euler.rate_hz);
  std::printf("sim_rkm_1e-4_steps_per_s=%.0f\n", rkm.rate_hz);
  std::printf("sim_realtime_s=%.0f\nsim_realtime_steps=%lld\nsim_realtime_rate_hz=%.1f\n",
              realtime.duration_s, static_cast<long long>(rt.steps), rt.rate_hz);
  std::printf("sim_realtime_sched_fifo=%d\n", rt.fifo ? 1 : 0);
  std::printf("sim_deadline_misses=%lld\nsim_deadline_miss_pct=%.3f\nsim_worst_late_ms=%.2f\n",
              static_cast<long long>(rt.deadline_misses),
              100.0 * rt.deadline_misses / std::max<std::int64_t>(1, rt.steps), rt.worst_late_ms);
  std::printf(
      "sim_shared_core_realtime_s=%.0f\nsim_shared_core_deadline_miss_pct=%.3f\n"
      "sim_shared_core_worst_late_ms=%.2f\n",
      shared.duration_s,
      100.0 * rt_shared.deadline_misses / std::max<std::int64_t>(1, rt_shared.steps),
      rt_shared.worst_late_ms);
  std::printf("sim_vs_haptic_rate=%.1f\n", euler.rate_hz / 1000.0);
  return 0;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: hvbench capture|push|carve|explore|rpc|fanout|sim|load [--quick]\n");
    return 2;
  }
  const std::string what = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  try {
    if (what == "capture") return Capture(quick);
    if (what == "push") return Push(quick);
    if (what == "carve") return Carve(quick);
    if (what == "explore") return Explore(quick);
    if (what == "rpc") return Rpc(quick);
    if (what == "fanout") return Fanout(quick);
    if (what == "sim") return Sim(quick);
    if (what == "load") return Load(quick);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hvbench: %s\n", e.what());
    return 1;
  }
  std::fprintf(
      stderr,
      "hvbench: unknown benchmark \"%s\" (capture, push, carve, explore, rpc, fanout, sim, load)\n",
      what.c_str());
  return 2;
}
