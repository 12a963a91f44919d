#include "solver/model/model_json.h"

#include <cmath>
#include <map>
#include <regex>
#include <set>

#include <nlohmann/json.hpp>

#include "solver/core/json_cursor.h"

namespace hv::model {
namespace {

using nlohmann::ordered_json;

constexpr double kUnitTolerance = 1e-6;

const std::regex& ScenePattern() {
  static const std::regex re("[a-z0-9-]{1,64}");
  return re;
}
const std::regex& ObjectIdPattern() {
  static const std::regex re("[A-Za-z0-9_-]{1,32}");
  return re;
}

std::string NodePath(std::size_t i) { return "/nodes/" + std::to_string(i); }
std::string ArcPath(std::size_t i) { return "/arcs/" + std::to_string(i); }

Polygon2 ReadPolygon(const JsonCursor& c, std::size_t min_points) {
  const std::size_t n = c.ArraySize(min_points, 100000);
  Polygon2 p;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) p.push_back(c.Element(i).Vector2());
  return p;
}

Interval ReadInterval(const JsonCursor& c) {
  c.ArraySize(2, 2);
  return {c.Element(0).Number(), c.Element(1).Number()};
}

Motion2 ReadMotion(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  c.CollectUnknownKeys({"theta", "t", "rms_residual_m"}, warnings);
  Motion2 m;
  m.theta = c.Member("theta").Number();
  m.t = c.Member("t").Vector2();
  if (auto r = c.OptionalMember("rms_residual_m")) m.rms_residual_m = r->NumberAtLeast(0.0, true);
  return m;
}

Node ReadNode(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  Node n;
  const JsonCursor id = c.Member("id");
  n.id = id.String();
  const JsonCursor kind = c.Member("kind");
  const std::string k = kind.String();
  if (k == "floor") {
    n.kind = NodeKind::kFloor;
  } else if (k == "free_space") {
    n.kind = NodeKind::kFreeSpace;
  } else if (k == "object") {
    n.kind = NodeKind::kObject;
  } else {
    kind.Fail("must be \"floor\", \"free_space\" or \"object\", got " + kind.Describe());
  }
  if (n.kind != NodeKind::kObject) {
    c.CollectUnknownKeys({"id", "kind"}, warnings);
    return n;
  }
  c.CollectUnknownKeys({"id", "kind", "centroid", "bbox_min", "bbox_max", "top_height", "volume",
                        "footprint", "mass", "friction", "markers"},
                       warnings);
  n.centroid = c.Member("centroid").Vector3();
  n.bbox_min = c.Member("bbox_min").Vector3();
  n.bbox_max = c.Member("bbox_max").Vector3();
  n.top_height = c.Member("top_height").Number();
  n.volume = c.Member("volume").NumberAtLeast(0.0, true);
  n.footprint = ReadPolygon(c.Member("footprint"), 3);
  if (auto m = c.OptionalMember("mass")) n.mass = m->NumberAtLeast(0.0, false);
  if (auto f = c.OptionalMember("friction")) n.friction = f->NumberAtLeast(0.0, true);
  const JsonCursor markers = c.Member("markers");
  const std::size_t nm = markers.ArraySize(0, 1024);
  for (std::size_t i = 0; i < nm; ++i) n.markers.push_back(markers.Element(i).Vector3());
  return n;
}

Constraint ReadConstraint(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  Constraint k;
  const JsonCursor type = c.Member("type");
  const auto parsed = ConstraintTypeFromString(type.String());
  if (!parsed) {
    type.Fail(
        "must be one of \"free\", \"bounded\", \"rail\", \"axis\", \"fixed\", \"unknown\", got " +
        type.Describe());
  }
  k.type = *parsed;
  c.CollectUnknownKeys({"type", "dof_translation", "dof_rotation", "confidence", "direction",
                        "limits", "center", "reason", "friction_weight_n"},
                       warnings);
  const auto dof = DofOf(k.type);
  if (dof) {
    // The degrees of freedom are redundant with the type; a mismatch means a
    // producer and a consumer would disagree about the object.
    const JsonCursor dt = c.Member("dof_translation");
    if (dt.Integer() != dof->translation) {
      dt.Fail("must be " + std::to_string(dof->translation) + " for type \"" +
              std::string(ToString(k.type)) + "\", got " + dt.Describe());
    }
    const JsonCursor dr = c.Member("dof_rotation");
    if (dr.Integer() != dof->rotation) {
      dr.Fail("must be " + std::to_string(dof->rotation) + " for type \"" +
              std::string(ToString(k.type)) + "\", got " + dr.Describe());
    }
  }
  k.confidence = c.Member("confidence").NumberInRange(0.0, 1.0);
  if (auto r = c.OptionalMember("reason")) k.reason = r->String();
  if (auto f = c.OptionalMember("friction_weight_n"))
    k.friction_weight_n = f->NumberInRange(0.0, 1e6);
  switch (k.type) {
    case ConstraintType::kRail: {
      const JsonCursor d = c.Member("direction");
      k.direction = d.Vector2();
      if (std::abs(k.direction.norm() - 1.0) > kUnitTolerance) {
        d.Fail("must have unit length, got length " + std::to_string(k.direction.norm()));
      }
      if (auto l = c.OptionalMember("limits")) {
        k.rail_limits = ReadInterval(*l);
        if (k.rail_limits->lo > k.rail_limits->hi)
          l->Fail("lower limit must not exceed upper limit");
      }
      break;
    }
    case ConstraintType::kAxis:
      k.center = c.Member("center").Vector2();
      break;
    case ConstraintType::kBounded: {
      const JsonCursor l = c.Member("limits");
      l.ExpectObject();
      k.limits_x = ReadInterval(l.Member("x"));
      if (k.limits_x.lo > k.limits_x.hi)
        l.Member("x").Fail("lower limit must not exceed upper limit");
      k.limits_y = ReadInterval(l.Member("y"));
      if (k.limits_y.lo > k.limits_y.hi)
        l.Member("y").Fail("lower limit must not exceed upper limit");
      break;
    }
    default:
      break;
  }
  return k;
}

PushEvidence ReadPush(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  c.CollectUnknownKeys(
      {"point", "direction", "distance", "peak_force_n", "motion", "relative_motion"}, warnings);
  PushEvidence p;
  p.point = c.Member("point").Vector3();
  const JsonCursor d = c.Member("direction");
  p.direction = d.Vector2();
  if (std::abs(p.direction.norm() - 1.0) > kUnitTolerance) {
    d.Fail("must have unit length, got length " + std::to_string(p.direction.norm()));
  }
  p.distance = c.Member("distance").NumberAtLeast(0.0, true);
  if (auto f = c.OptionalMember("peak_force_n")) p.peak_force_n = f->NumberAtLeast(0.0, true);
  p.motion = ReadMotion(c.Member("motion"), warnings);
  if (auto r = c.OptionalMember("relative_motion")) p.relative_motion = ReadMotion(*r, warnings);
  return p;
}

Arc ReadArc(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  const JsonCursor kind = c.Member("kind");
  const std::string k = kind.String();
  Arc a;
  if (k == "support") {
    c.CollectUnknownKeys(
        {"kind", "parent", "child", "constraint", "contact", "free_space", "evidence"}, warnings);
    a.kind = ArcKind::kSupport;
    a.parent = c.Member("parent").String();
    a.child = c.Member("child").String();
    a.constraint = ReadConstraint(c.Member("constraint"), warnings);
    if (auto contact = c.OptionalMember("contact")) {
      contact->CollectUnknownKeys({"height", "polygon"}, warnings);
      a.contact_height = contact->Member("height").Number();
      if (auto poly = contact->OptionalMember("polygon")) a.contact_polygon = ReadPolygon(*poly, 0);
    }
    if (auto fs = c.OptionalMember("free_space")) {
      fs->CollectUnknownKeys({"polygon"}, warnings);
      a.free_space = ReadPolygon(fs->Member("polygon"), 0);
    }
    if (auto ev = c.OptionalMember("evidence")) {
      ev->CollectUnknownKeys({"pushes"}, warnings);
      if (auto pushes = ev->OptionalMember("pushes")) {
        const std::size_t n = pushes->ArraySize(0, 10000);
        for (std::size_t i = 0; i < n; ++i)
          a.pushes.push_back(ReadPush(pushes->Element(i), warnings));
      }
    }
  } else if (k == "adjacent") {
    c.CollectUnknownKeys({"kind", "a", "b"}, warnings);
    a.kind = ArcKind::kAdjacent;
    a.a = c.Member("a").String();
    a.b = c.Member("b").String();
  } else if (k == "free") {
    c.CollectUnknownKeys({"kind", "child"}, warnings);
    a.kind = ArcKind::kFree;
    a.child = c.Member("child").String();
  } else {
    kind.Fail("must be \"support\", \"adjacent\" or \"free\", got " + kind.Describe());
  }
  return a;
}

}  // namespace

Model ParseModel(const std::string& text, const std::string& source,
                 std::vector<std::string>* warnings) {
  const nlohmann::json doc = ParseJsonText(text, source);
  const JsonCursor root(doc, source);
  root.ExpectObject();
  root.CollectUnknownKeys({"format", "scene", "version", "complete", "nodes", "arcs"}, warnings);
  const JsonCursor format = root.Member("format");
  if (format.String() != kFormat) {
    format.Fail(std::string("must be \"") + kFormat + "\", got " + format.Describe());
  }
  Model m;
  m.scene = root.Member("scene").String();
  m.version = root.Member("version").Integer();
  m.complete = root.Member("complete").Boolean();
  const JsonCursor nodes = root.Member("nodes");
  const std::size_t nn = nodes.ArraySize(2, 100000);
  for (std::size_t i = 0; i < nn; ++i) m.nodes.push_back(ReadNode(nodes.Element(i), warnings));
  const JsonCursor arcs = root.Member("arcs");
  const std::size_t na = arcs.ArraySize(0, 100000);
  for (std::size_t i = 0; i < na; ++i) m.arcs.push_back(ReadArc(arcs.Element(i), warnings));
  ValidateModel(m, source);
  return m;
}

Model LoadModelFile(const std::string& path, std::vector<std::string>* warnings) {
  return ParseModel(ReadTextFile(path), path, warnings);
}

void ValidateModel(const Model& m, const std::string& source) {
  auto fail = [&](const std::string& path, const std::string& rule) {
    throw FormatError(source, path, rule);
  };
  auto quote = [](const std::string& s) { return "\"" + s + "\""; };
  if (!std::regex_match(m.scene, ScenePattern()))
    fail("/scene", quote(m.scene) + " must match [a-z0-9-]{1,64}");
  if (m.version < 1) fail("/version", "must be >= 1, got " + std::to_string(m.version));

  // Nodes.
  std::map<std::string, std::size_t> node_index;
  int floors = 0, free_spaces = 0;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const Node& n = m.nodes[i];
    const std::string p = NodePath(i);
    if (!node_index.emplace(n.id, i).second) {
      fail(p + "/id", quote(n.id) + " is already the id of " + NodePath(node_index[n.id]));
    }
    switch (n.kind) {
      case NodeKind::kFloor:
        ++floors;
        if (n.id != kFloorId)
          fail(p + "/id", "the floor node must have id \"FL\", got " + quote(n.id));
        break;
      case NodeKind::kFreeSpace:
        ++free_spaces;
        if (n.id != kFreeSpaceId)
          fail(p + "/id", "the free_space node must have id \"FREE\", got " + quote(n.id));
        break;
      case NodeKind::kObject: {
        if (n.id == kFloorId || n.id == kFreeSpaceId) fail(p + "/id", quote(n.id) + " is reserved");
        if (!std::regex_match(n.id, ObjectIdPattern()))
          fail(p + "/id", quote(n.id) + " must match [A-Za-z0-9_-]{1,32}");
        const bool finite = n.centroid.allFinite() && n.bbox_min.allFinite() &&
                            n.bbox_max.allFinite() && std::isfinite(n.top_height) &&
                            std::isfinite(n.volume);
        if (!finite) fail(p, "geometry must be finite");
        for (int d = 0; d < 3; ++d) {
          if (n.bbox_min[d] > n.bbox_max[d]) {
            fail(p + "/bbox_min/" + std::to_string(d),
                 "must not exceed bbox_max/" + std::to_string(d));
          }
        }
        if (n.volume < 0.0) fail(p + "/volume", "must be >= 0");
        if (n.footprint.size() < 3) fail(p + "/footprint", "must have at least 3 points");
        if (n.mass && !(*n.mass > 0.0)) fail(p + "/mass", "must be > 0 or null");
        if (n.friction && !(*n.friction >= 0.0)) fail(p + "/friction", "must be >= 0 or null");
        break;
      }
    }
  }
  if (floors != 1)
    fail("/nodes", "must have exactly one node of kind \"floor\", got " + std::to_string(floors));
  if (free_spaces != 1) {
    fail("/nodes",
         "must have exactly one node of kind \"free_space\", got " + std::to_string(free_spaces));
  }
  auto is_object = [&](const std::string& id) {
    auto it = node_index.find(id);
    return it != node_index.end() && m.nodes[it->second].kind == NodeKind::kObject;
  };

  // Support arcs: one per object, parents exist, a tree rooted at FL.
  std::map<std::string, std::size_t> support_of;  // child -> arc index
  std::set<std::string> has_children;
  for (std::size_t j = 0; j < m.arcs.size(); ++j) {
    const Arc& a = m.arcs[j];
    if (a.kind != ArcKind::kSupport) continue;
    const std::string p = ArcPath(j);
    if (!is_object(a.child)) fail(p + "/child", quote(a.child) + " names no object node");
    if (a.parent != kFloorId && !is_object(a.parent)) {
      fail(p + "/parent", quote(a.parent) + " must be \"FL\" or an object node");
    }
    if (a.parent == a.child) fail(p + "/parent", "an object cannot support itself");
    if (!support_of.emplace(a.child, j).second) {
      fail(p + "/child",
           quote(a.child) + " already has a support arc: " + ArcPath(support_of[a.child]));
    }
    has_children.insert(a.parent);
    const Constraint& k = a.constraint;
    if (!(k.confidence >= 0.0 && k.confidence <= 1.0))
      fail(p + "/constraint/confidence", "must be in [0, 1]");
    if (k.type == ConstraintType::kRail && std::abs(k.direction.norm() - 1.0) > kUnitTolerance) {
      fail(p + "/constraint/direction", "must have unit length");
    }
    if (k.type == ConstraintType::kUnknown && m.complete) {
      fail(p + "/constraint/type", "\"unknown\" is not allowed in a model with \"complete\": true");
    }
    for (std::size_t i = 0; i < a.pushes.size(); ++i) {
      const PushEvidence& e = a.pushes[i];
      const std::string pp = p + "/evidence/pushes/" + std::to_string(i);
      if (!(e.point.allFinite() && e.direction.allFinite() && std::isfinite(e.distance) &&
            std::isfinite(e.motion.theta) && e.motion.t.allFinite())) {
        fail(pp, "numbers must be finite");
      }
    }
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const Node& n = m.nodes[i];
    if (n.kind == NodeKind::kObject && !support_of.count(n.id)) {
      fail(NodePath(i), "object " + quote(n.id) + " has no support arc");
    }
  }
  for (const auto& [child, j] : support_of) {
    // Walk to the root; more steps than objects means a cycle.
    std::string cur = child, chain = child;
    for (std::size_t steps = 0; cur != kFloorId; ++steps) {
      cur = m.arcs[support_of.at(cur)].parent;
      chain += " -> " + cur;
      if (cur == child || steps > support_of.size()) {
        fail(ArcPath(j) + "/parent",
             "support arcs must form a tree rooted at \"FL\": cycle " + chain);
      }
    }
  }

  // Adjacent and free arcs.
  std::set<std::pair<std::string, std::string>> adjacent_pairs;
  std::set<std::string> free_children;
  for (std::size_t j = 0; j < m.arcs.size(); ++j) {
    const Arc& a = m.arcs[j];
    const std::string p = ArcPath(j);
    if (a.kind == ArcKind::kAdjacent) {
      if (!is_object(a.a)) fail(p + "/a", quote(a.a) + " names no object node");
      if (!is_object(a.b)) fail(p + "/b", quote(a.b) + " names no object node");
      if (a.a == a.b) fail(p + "/b", "an object cannot be adjacent to itself");
      const std::string& pa = m.arcs[support_of.at(a.a)].parent;
      const std::string& pb = m.arcs[support_of.at(a.b)].parent;
      if (pa != pb) {
        fail(p, "adjacent objects must stand on the same parent: " + quote(a.a) + " is on " +
                    quote(pa) + ", " + quote(a.b) + " on " + quote(pb));
      }
      const auto key = std::minmax(a.a, a.b);
      if (!adjacent_pairs.insert(key).second)
        fail(p, "duplicate adjacent arc " + quote(a.a) + " - " + quote(a.b));
    } else if (a.kind == ArcKind::kFree) {
      if (!is_object(a.child)) fail(p + "/child", quote(a.child) + " names no object node");
      if (has_children.count(a.child)) {
        fail(p + "/child",
             quote(a.child) + " supports another object, so it cannot be picked up (no free arc)");
      }
      if (!free_children.insert(a.child).second)
        fail(p + "/child", "duplicate free arc for " + quote(a.child));
    }
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const Node& n = m.nodes[i];
    if (n.kind == NodeKind::kObject && !has_children.count(n.id) && !free_children.count(n.id)) {
      fail(NodePath(i), "leaf object " + quote(n.id) + " needs a free arc to \"FREE\"");
    }
  }
}

namespace {

ordered_json Vec(const Eigen::Vector2d& v) { return ordered_json::array({v.x(), v.y()}); }
ordered_json Vec(const Eigen::Vector3d& v) { return ordered_json::array({v.x(), v.y(), v.z()}); }
ordered_json Poly(const Polygon2& p) {
  ordered_json out = ordered_json::array();
  for (const auto& q : p) out.push_back(Vec(q));
  return out;
}
ordered_json Opt(const std::optional<double>& x) {
  return x ? ordered_json(*x) : ordered_json(nullptr);
}

ordered_json MotionJson(const Motion2& m) {
  ordered_json j;
  j["theta"] = m.theta;
  j["t"] = Vec(m.t);
  if (m.rms_residual_m) j["rms_residual_m"] = *m.rms_residual_m;
  return j;
}

ordered_json ConstraintJson(const Constraint& k) {
  ordered_json j;
  j["type"] = std::string(ToString(k.type));
  const auto dof = DofOf(k.type);
  j["dof_translation"] = dof ? ordered_json(dof->translation) : ordered_json(nullptr);
  j["dof_rotation"] = dof ? ordered_json(dof->rotation) : ordered_json(nullptr);
  switch (k.type) {
    case ConstraintType::kRail:
      j["direction"] = Vec(k.direction);
      if (k.rail_limits) j["limits"] = {k.rail_limits->lo, k.rail_limits->hi};
      break;
    case ConstraintType::kAxis:
      j["center"] = Vec(k.center);
      break;
    case ConstraintType::kBounded:
      j["limits"] = {{"x", {k.limits_x.lo, k.limits_x.hi}}, {"y", {k.limits_y.lo, k.limits_y.hi}}};
      break;
    default:
      break;
  }
  j["confidence"] = k.confidence;
  if (k.reason) j["reason"] = *k.reason;
  if (k.friction_weight_n) j["friction_weight_n"] = *k.friction_weight_n;
  return j;
}

}  // namespace

std::string ModelToJsonText(const Model& m, int indent) {
  ordered_json j;
  j["format"] = kFormat;
  j["scene"] = m.scene;
  j["version"] = m.version;
  j["complete"] = m.complete;
  j["nodes"] = ordered_json::array();
  for (const Node& n : m.nodes) {
    ordered_json o;
    o["id"] = n.id;
    o["kind"] = n.kind == NodeKind::kFloor       ? "floor"
                : n.kind == NodeKind::kFreeSpace ? "free_space"
                                                 : "object";
    if (n.kind == NodeKind::kObject) {
      o["centroid"] = Vec(n.centroid);
      o["bbox_min"] = Vec(n.bbox_min);
      o["bbox_max"] = Vec(n.bbox_max);
      o["top_height"] = n.top_height;
      o["volume"] = n.volume;
      o["footprint"] = Poly(n.footprint);
      o["mass"] = Opt(n.mass);
      o["friction"] = Opt(n.friction);
      o["markers"] = ordered_json::array();
      for (const auto& mk : n.markers) o["markers"].push_back(Vec(mk));
    }
    j["nodes"].push_back(o);
  }
  j["arcs"] = ordered_json::array();
  for (const Arc& a : m.arcs) {
    ordered_json o;
    switch (a.kind) {
      case ArcKind::kSupport: {
        o["kind"] = "support";
        o["parent"] = a.parent;
        o["child"] = a.child;
        o["constraint"] = ConstraintJson(a.constraint);
        if (a.contact_height)
          o["contact"] = {{"height", *a.contact_height}, {"polygon", Poly(a.contact_polygon)}};
        if (a.free_space) o["free_space"] = {{"polygon", Poly(*a.free_space)}};
        ordered_json pushes = ordered_json::array();
        for (const PushEvidence& e : a.pushes) {
          ordered_json pj;
          pj["point"] = Vec(e.point);
          pj["direction"] = Vec(e.direction);
          pj["distance"] = e.distance;
          pj["peak_force_n"] = Opt(e.peak_force_n);
          pj["motion"] = MotionJson(e.motion);
          if (e.relative_motion) pj["relative_motion"] = MotionJson(*e.relative_motion);
          pushes.push_back(pj);
        }
        o["evidence"] = {{"pushes", pushes}};
        break;
      }
      case ArcKind::kAdjacent:
        o["kind"] = "adjacent";
        o["a"] = a.a;
        o["b"] = a.b;
        break;
      case ArcKind::kFree:
        o["kind"] = "free";
        o["child"] = a.child;
        break;
    }
    j["arcs"].push_back(o);
  }
  return j.dump(indent) + (indent >= 0 ? "\n" : "");
}

}  // namespace hv::model
