#include "clients/sim/haptic_script.h"

#include <algorithm>

#include "solver/core/json_cursor.h"

namespace hv::sim {
namespace {

// The segment [k, k+1] that holds t (k = -1 before the first waypoint).
std::size_t SegmentOf(const std::vector<HapticWaypoint>& path, double t) {
  std::size_t k = 0;
  while (k + 1 < path.size() && path[k + 1].t_s <= t) ++k;
  return k;
}

}  // namespace

Eigen::Vector3d HapticScript::PositionAt(double t) const {
  if (t <= path.front().t_s) return path.front().position;
  const std::size_t k = SegmentOf(path, t);
  if (k + 1 >= path.size()) return path.back().position;
  const auto &a = path[k], &b = path[k + 1];
  const double span = b.t_s - a.t_s;
  const double s = span > 0 ? (t - a.t_s) / span : 1.0;
  return a.position + s * (b.position - a.position);
}

Eigen::Vector3d HapticScript::VelocityAt(double t) const {
  if (t < path.front().t_s) return Eigen::Vector3d::Zero();
  const std::size_t k = SegmentOf(path, t);
  if (k + 1 >= path.size()) return Eigen::Vector3d::Zero();
  const auto &a = path[k], &b = path[k + 1];
  const double span = b.t_s - a.t_s;
  return span > 0 ? Eigen::Vector3d((b.position - a.position) / span) : Eigen::Vector3d::Zero();
}

HapticScript ParseHapticScript(const std::string& text, const std::string& source,
                               std::vector<std::string>* warnings) {
  const nlohmann::json doc = ParseJsonText(text, source);
  const JsonCursor c(doc, source);
  c.ExpectObject();
  if (warnings)
    c.CollectUnknownKeys({"format", "grasp_at", "path", "stiffness", "damping"}, warnings);
  const JsonCursor format = c.Member("format");
  if (format.String() != "hv-haptic/1")
    format.Fail("must be \"hv-haptic/1\", got " + format.Describe());
  HapticScript s;
  s.grasp_at = c.Member("grasp_at").Vector3();
  const JsonCursor path = c.Member("path");
  const std::size_t n = path.ArraySize(1, 100000);
  for (std::size_t i = 0; i < n; ++i) {
    const JsonCursor w = path.Element(i);
    w.ArraySize(4, 4);
    HapticWaypoint p;
    p.t_s = w.Element(0).NumberAtLeast(0.0, true);
    if (i > 0 && p.t_s < s.path.back().t_s)
      w.Element(0).Fail("times must not decrease (the waypoint before is at " +
                        std::to_string(s.path.back().t_s) + " s)");
    p.position = {w.Element(1).Number(), w.Element(2).Number(), w.Element(3).Number()};
    s.path.push_back(p);
  }
  // Stable at the 1 ms step for bodies down to 20 g: sqrt(k / m) * step < 1.
  if (auto k = c.OptionalMember("stiffness")) s.stiffness_n_m = k->NumberInRange(1.0, 2.0e4);
  if (auto d = c.OptionalMember("damping")) s.damping_ns_m = d->NumberInRange(0.0, 20.0);
  return s;
}

HapticScript LoadHapticScript(const std::string& path, std::vector<std::string>* warnings) {
  return ParseHapticScript(ReadTextFile(path), path, warnings);
}

}  // namespace hv::sim
