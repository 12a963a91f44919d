#include "devices/scene/scene_json.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include <nlohmann/json.hpp>

#include "solver/core/json_cursor.h"

namespace hv::scene {
namespace {

using nlohmann::ordered_json;

// Two footprints closer than this count as touching, not overlapping: the
// scene files place adjacent blocks exactly face to face.
constexpr double kOverlapToleranceM = 1e-6;
constexpr double kUnitTolerance = 1e-9;

const std::regex& NamePattern() {
  static const std::regex re("[a-z0-9-]{1,64}");
  return re;
}
const std::regex& IdPattern() {
  static const std::regex re("[a-z0-9_-]{1,32}");
  return re;
}

std::string ObjectPath(std::size_t i) { return "/objects/" + std::to_string(i); }

std::string Mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f mm", metres * 1000.0);
  return buf;
}

Interval ReadInterval(const JsonCursor& c, bool must_contain_zero) {
  c.ArraySize(2, 2);
  Interval iv{c.Element(0).Number(), c.Element(1).Number()};
  if (iv.lo > iv.hi) {
    c.Fail("lower limit " + c.Element(0).Describe() + " must not exceed upper limit " +
           c.Element(1).Describe());
  }
  if (must_contain_zero && (iv.lo > 0.0 || iv.hi < 0.0)) {
    c.Fail("limits are offsets from the start position and must contain 0, got [" +
           c.Element(0).Describe() + ", " + c.Element(1).Describe() + "]");
  }
  return iv;
}

Shape ReadShape(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  const JsonCursor type = c.Member("type");
  const std::string t = type.String();
  if (t == "box") {
    c.CollectUnknownKeys({"type", "size"}, warnings);
    const JsonCursor size = c.Member("size");
    size.ArraySize(3, 3);
    Shape s = Shape::Box(size.Element(0).NumberAtLeast(0.0, false),
                         size.Element(1).NumberAtLeast(0.0, false),
                         size.Element(2).NumberAtLeast(0.0, false));
    return s;
  }
  if (t == "cylinder") {
    c.CollectUnknownKeys({"type", "radius", "height"}, warnings);
    return Shape::Cylinder(c.Member("radius").NumberAtLeast(0.0, false),
                           c.Member("height").NumberAtLeast(0.0, false));
  }
  type.Fail("must be \"box\" or \"cylinder\", got " + type.Describe());
}

TrueConstraint ReadConstraint(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  const JsonCursor type = c.Member("type");
  const auto parsed = ConstraintTypeFromString(type.String());
  if (!parsed || *parsed == ConstraintType::kUnknown) {
    type.Fail("must be one of \"free\", \"bounded\", \"rail\", \"axis\", \"fixed\", got " +
              type.Describe());
  }
  TrueConstraint k;
  k.type = *parsed;
  switch (k.type) {
    case ConstraintType::kBounded: {
      c.CollectUnknownKeys({"type", "limits"}, warnings);
      const JsonCursor limits = c.Member("limits");
      limits.ExpectObject();
      limits.CollectUnknownKeys({"x", "y"}, warnings);
      k.bounded_x = ReadInterval(limits.Member("x"), true);
      k.bounded_y = ReadInterval(limits.Member("y"), true);
      break;
    }
    case ConstraintType::kRail: {
      c.CollectUnknownKeys({"type", "direction", "limits"}, warnings);
      const JsonCursor dir = c.Member("direction");
      const Eigen::Vector2d d = dir.Vector2();
      if (!(d.norm() > kUnitTolerance)) dir.Fail("must not be the zero vector");
      // Normalise, but keep a vector that is unit to round-off bit for bit, so
      // that writing and reading a scene gives back the same numbers.
      k.rail_direction = std::abs(d.norm() - 1.0) > 1e-12 ? Eigen::Vector2d(d.normalized()) : d;
      if (auto limits = c.OptionalMember("limits")) k.rail_limits = ReadInterval(*limits, true);
      break;
    }
    case ConstraintType::kAxis: {
      c.CollectUnknownKeys({"type", "center"}, warnings);
      if (auto center = c.OptionalMember("center")) k.axis_center = center->Vector2();
      break;
    }
    default:
      c.CollectUnknownKeys({"type"}, warnings);
      break;
  }
  return k;
}

SceneObject ReadObject(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  c.CollectUnknownKeys({"id", "shape", "on", "pose", "mass", "friction", "constraint", "markers"},
                       warnings);
  SceneObject o;
  const JsonCursor id = c.Member("id");
  o.id = id.String();
  if (!std::regex_match(o.id, IdPattern())) id.Fail(id.Describe() + " must match [a-z0-9_-]{1,32}");
  if (o.id == kFloorId) id.Fail("\"floor\" is reserved for the table");
  o.shape = ReadShape(c.Member("shape"), warnings);
  o.on = c.Member("on").String();
  const JsonCursor pose = c.Member("pose");
  pose.ExpectObject();
  pose.CollectUnknownKeys({"x", "y", "yaw"}, warnings);
  o.pose.x = pose.Member("x").Number();
  o.pose.y = pose.Member("y").Number();
  if (auto yaw = pose.OptionalMember("yaw")) o.pose.yaw = yaw->Number();
  o.mass = c.Member("mass").NumberAtLeast(0.0, false);
  if (auto f = c.OptionalMember("friction")) o.friction = f->NumberAtLeast(0.0, true);
  // A missing constraint means the most common case, a free object.
  if (auto k = c.OptionalMember("constraint")) o.constraint = ReadConstraint(*k, warnings);
  if (auto m = c.OptionalMember("markers")) {
    if (m->value().is_string()) {
      if (m->String() != "auto")
        m->Fail("must be \"auto\" or a list of [x, y], got " + m->Describe());
    } else {
      const std::size_t n = m->ArraySize(0, 64);
      o.markers.automatic = false;
      for (std::size_t i = 0; i < n; ++i) o.markers.points.push_back(m->Element(i).Vector2());
    }
  }
  return o;
}

DeviceSettings ReadDevices(const JsonCursor& c, std::vector<std::string>* warnings) {
  c.ExpectObject();
  c.CollectUnknownKeys({"range_sensor", "camera", "manipulator", "faults"}, warnings);
  DeviceSettings d;
  if (auto r = c.OptionalMember("range_sensor")) {
    r->CollectUnknownKeys({"width", "height", "noise_m", "dropout"}, warnings);
    if (auto v = r->OptionalMember("width")) d.range_sensor.width = v->IntegerInRange(8, 8192);
    if (auto v = r->OptionalMember("height")) d.range_sensor.height = v->IntegerInRange(8, 8192);
    if (auto v = r->OptionalMember("noise_m")) d.range_sensor.noise_m = v->NumberAtLeast(0.0, true);
    if (auto v = r->OptionalMember("dropout")) d.range_sensor.dropout = v->NumberInRange(0.0, 1.0);
  }
  if (auto cam = c.OptionalMember("camera")) {
    cam->CollectUnknownKeys({"width", "height", "noise_dn", "blur_px"}, warnings);
    if (auto v = cam->OptionalMember("width")) d.camera.width = v->IntegerInRange(8, 8192);
    if (auto v = cam->OptionalMember("height")) d.camera.height = v->IntegerInRange(8, 8192);
    if (auto v = cam->OptionalMember("noise_dn")) d.camera.noise_dn = v->NumberAtLeast(0.0, true);
    if (auto v = cam->OptionalMember("blur_px")) d.camera.blur_px = v->NumberAtLeast(0.0, true);
  }
  if (auto m = c.OptionalMember("manipulator")) {
    m->CollectUnknownKeys({"max_force_n", "push_distance_m", "push_speed_m_s"}, warnings);
    if (auto v = m->OptionalMember("max_force_n"))
      d.manipulator.max_force_n = v->NumberAtLeast(0.0, false);
    if (auto v = m->OptionalMember("push_distance_m")) {
      d.manipulator.push_distance_m = v->NumberAtLeast(0.0, false);
    }
    if (auto v = m->OptionalMember("push_speed_m_s")) {
      d.manipulator.push_speed_m_s = v->NumberAtLeast(0.0, false);
    }
  }
  if (auto f = c.OptionalMember("faults")) {
    f->CollectUnknownKeys({"occluded_marks", "slipping_finger", "timeout"}, warnings);
    if (auto v = f->OptionalMember("occluded_marks"))
      d.faults.occluded_marks = v->NumberInRange(0.0, 1.0);
    if (auto v = f->OptionalMember("slipping_finger")) d.faults.slipping_finger = v->Boolean();
    if (auto v = f->OptionalMember("timeout")) {
      const std::size_t n = v->ArraySize(0, 3);
      for (std::size_t i = 0; i < n; ++i) {
        const JsonCursor e = v->Element(i);
        const std::string name = e.String();
        if (name == "range_sensor") {
          d.faults.range_sensor_timeout = true;
        } else if (name == "camera") {
          d.faults.camera_timeout = true;
        } else if (name == "manipulator") {
          d.faults.manipulator_timeout = true;
        } else {
          e.Fail("must be \"range_sensor\", \"camera\" or \"manipulator\", got " + e.Describe());
        }
      }
    }
  }
  return d;
}

// Throws unless `x` is finite; used on scenes built in code.
void DemandFinite(double x, const std::string& source, const std::string& path) {
  if (!std::isfinite(x)) throw FormatError(source, path, "must be a finite number");
}

}  // namespace

Scene ParseScene(const std::string& text, const std::string& source,
                 std::vector<std::string>* warnings) {
  const nlohmann::json doc = ParseJsonText(text, source);
  const JsonCursor root(doc, source);
  root.ExpectObject();
  root.CollectUnknownKeys({"format", "name", "floor", "objects", "devices", "seed"}, warnings);

  const JsonCursor format = root.Member("format");
  if (format.String() != kFormat) {
    format.Fail(std::string("must be \"") + kFormat + "\", got " + format.Describe());
  }
  Scene s;
  const JsonCursor name = root.Member("name");
  s.name = name.String();
  if (!std::regex_match(s.name, NamePattern())) {
    name.Fail(name.Describe() + " must match [a-z0-9-]{1,64}");
  }

  const JsonCursor floor = root.Member("floor");
  floor.ExpectObject();
  floor.CollectUnknownKeys({"size", "friction"}, warnings);
  const JsonCursor size = floor.Member("size");
  size.ArraySize(2, 2);
  s.floor.size = {size.Element(0).NumberAtLeast(0.0, false),
                  size.Element(1).NumberAtLeast(0.0, false)};
  s.floor.friction = floor.Member("friction").NumberAtLeast(0.0, true);

  const JsonCursor objects = root.Member("objects");
  const std::size_t n = objects.ArraySize(1, kMaxObjects);
  for (std::size_t i = 0; i < n; ++i) s.objects.push_back(ReadObject(objects.Element(i), warnings));

  if (auto devices = root.OptionalMember("devices")) s.devices = ReadDevices(*devices, warnings);
  if (auto seed = root.OptionalMember("seed")) s.seed = seed->Integer();

  ValidateScene(s, source);
  return s;
}

Scene LoadSceneFile(const std::string& path, std::vector<std::string>* warnings) {
  return ParseScene(ReadTextFile(path), path, warnings);
}

void ValidateScene(const Scene& s, const std::string& source) {
  auto fail = [&](const std::string& path, const std::string& rule) {
    throw FormatError(source, path, rule);
  };
  if (!std::regex_match(s.name, NamePattern()))
    fail("/name", "\"" + s.name + "\" must match [a-z0-9-]{1,64}");
  if (!(s.floor.size.x() > 0.0 && s.floor.size.y() > 0.0 && s.floor.size.allFinite())) {
    fail("/floor/size", "must be two positive finite numbers");
  }
  if (!(s.floor.friction >= 0.0 && std::isfinite(s.floor.friction)))
    fail("/floor/friction", "must be >= 0");
  if (s.objects.empty() || s.objects.size() > kMaxObjects) {
    fail("/objects", "must have 1 to " + std::to_string(kMaxObjects) + " objects, got " +
                         std::to_string(s.objects.size()));
  }

  // Per-object values (a scene built in code has not been through the reader).
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const std::string p = ObjectPath(i);
    if (!std::regex_match(o.id, IdPattern()))
      fail(p + "/id", "\"" + o.id + "\" must match [a-z0-9_-]{1,32}");
    if (o.id == kFloorId) fail(p + "/id", "\"floor\" is reserved for the table");
    for (std::size_t j = 0; j < i; ++j) {
      if (s.objects[j].id == o.id)
        fail(p + "/id", "\"" + o.id + "\" is already the id of " + ObjectPath(j));
    }
    DemandFinite(o.pose.x, source, p + "/pose/x");
    DemandFinite(o.pose.y, source, p + "/pose/y");
    DemandFinite(o.pose.yaw, source, p + "/pose/yaw");
    if (!(o.mass > 0.0 && std::isfinite(o.mass))) fail(p + "/mass", "must be > 0");
    if (o.friction && !(*o.friction >= 0.0 && std::isfinite(*o.friction)))
      fail(p + "/friction", "must be >= 0");
    const bool shape_ok =
        o.shape.type == Shape::Type::kBox
            ? (o.shape.box_size.array() > 0.0).all() && o.shape.box_size.allFinite()
            : o.shape.radius > 0.0 && o.shape.cylinder_height > 0.0 &&
                  std::isfinite(o.shape.radius) && std::isfinite(o.shape.cylinder_height);
    if (!shape_ok) fail(p + "/shape", "dimensions must be positive finite numbers");
    if (o.constraint.type == ConstraintType::kUnknown)
      fail(p + "/constraint/type", "must be a known class");
    if (o.constraint.type == ConstraintType::kRail &&
        std::abs(o.constraint.rail_direction.norm() - 1.0) > 1e-6) {
      fail(p + "/constraint/direction", "must be a unit vector");
    }
  }

  // References and cycles in `on`.
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    if (o.on != kFloorId && !s.IndexOf(o.on)) {
      fail(ObjectPath(i) + "/on", "\"" + o.on + "\" names no object");
    }
  }
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    std::string chain = s.objects[i].id;
    std::size_t cur = i;
    for (std::size_t steps = 0; s.objects[cur].on != kFloorId; ++steps) {
      cur = *s.IndexOf(s.objects[cur].on);
      chain += " -> " + s.objects[cur].id;
      if (cur == i || steps > s.objects.size()) {
        fail(ObjectPath(i) + "/on", "support cycle: " + chain);
      }
    }
  }

  // Each centre on its parent's top face; markers on its own top face.
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const SceneObject& o = s.objects[i];
    const Eigen::Vector2d c(o.pose.x, o.pose.y);
    bool on_top;
    if (o.on == kFloorId) {
      on_top =
          std::abs(c.x()) <= 0.5 * s.floor.size.x() && std::abs(c.y()) <= 0.5 * s.floor.size.y();
    } else {
      on_top = s.FootprintOf(*s.IndexOf(o.on)).Contains(c, kOverlapToleranceM);
    }
    if (!on_top) {
      std::ostringstream os;
      os << "centre (" << c.x() << ", " << c.y() << ") lies off the top face of \"" << o.on << "\"";
      fail(ObjectPath(i) + "/pose", os.str());
    }
    if (!o.markers.automatic) {
      // The top face in the object's own frame.
      const Footprint top = o.shape.FootprintAt({0.0, 0.0}, 0.0);
      for (std::size_t m = 0; m < o.markers.points.size(); ++m) {
        const Eigen::Vector2d& q = o.markers.points[m];
        if (!q.allFinite()) fail(ObjectPath(i) + "/markers/" + std::to_string(m), "must be finite");
        if (!top.Contains(q, kOverlapToleranceM)) {
          std::ostringstream os;
          os << "mark (" << q.x() << ", " << q.y() << ") lies off the object's top face";
          fail(ObjectPath(i) + "/markers/" + std::to_string(m), os.str());
        }
      }
    }
  }

  // No two solids share volume: overlapping height ranges and footprints.
  for (std::size_t j = 0; j < s.objects.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const double z_overlap =
          std::min(s.TopHeight(i), s.TopHeight(j)) - std::max(s.BaseHeight(i), s.BaseHeight(j));
      if (z_overlap <= kOverlapToleranceM) continue;
      const double sep = SignedSeparation(s.FootprintOf(i), s.FootprintOf(j));
      if (sep < -kOverlapToleranceM) {
        fail(ObjectPath(j) + "/pose", "\"" + s.objects[j].id + "\" overlaps \"" + s.objects[i].id +
                                          "\" (" + ObjectPath(i) + ") by " + Mm(-sep));
      }
    }
  }

  const auto& d = s.devices;
  if (d.range_sensor.width < 8 || d.range_sensor.height < 8)
    fail("/devices/range_sensor", "image must be at least 8 x 8");
  if (!(d.range_sensor.noise_m >= 0.0)) fail("/devices/range_sensor/noise_m", "must be >= 0");
  if (!(d.range_sensor.dropout >= 0.0 && d.range_sensor.dropout <= 1.0))
    fail("/devices/range_sensor/dropout", "must be in [0, 1]");
  if (d.camera.width < 8 || d.camera.height < 8)
    fail("/devices/camera", "image must be at least 8 x 8");
  if (!(d.camera.noise_dn >= 0.0)) fail("/devices/camera/noise_dn", "must be >= 0");
  if (!(d.camera.blur_px >= 0.0)) fail("/devices/camera/blur_px", "must be >= 0");
  if (!(d.manipulator.max_force_n > 0.0)) fail("/devices/manipulator/max_force_n", "must be > 0");
  if (!(d.manipulator.push_distance_m > 0.0))
    fail("/devices/manipulator/push_distance_m", "must be > 0");
  if (!(d.manipulator.push_speed_m_s > 0.0))
    fail("/devices/manipulator/push_speed_m_s", "must be > 0");
}

namespace {

ordered_json IntervalJson(const Interval& iv) { return ordered_json::array({iv.lo, iv.hi}); }

ordered_json ObjectJson(const SceneObject& o) {
  ordered_json j;
  j["id"] = o.id;
  if (o.shape.type == Shape::Type::kBox) {
    j["shape"] = {{"type", "box"},
                  {"size", {o.shape.box_size.x(), o.shape.box_size.y(), o.shape.box_size.z()}}};
  } else {
    j["shape"] = {
        {"type", "cylinder"}, {"radius", o.shape.radius}, {"height", o.shape.cylinder_height}};
  }
  j["on"] = o.on;
  j["pose"] = {{"x", o.pose.x}, {"y", o.pose.y}, {"yaw", o.pose.yaw}};
  j["mass"] = o.mass;
  if (o.friction) j["friction"] = *o.friction;
  ordered_json k;
  k["type"] = std::string(ToString(o.constraint.type));
  switch (o.constraint.type) {
    case ConstraintType::kBounded:
      k["limits"] = {{"x", IntervalJson(o.constraint.bounded_x)},
                     {"y", IntervalJson(o.constraint.bounded_y)}};
      break;
    case ConstraintType::kRail:
      k["direction"] = {o.constraint.rail_direction.x(), o.constraint.rail_direction.y()};
      if (o.constraint.rail_limits) k["limits"] = IntervalJson(*o.constraint.rail_limits);
      break;
    case ConstraintType::kAxis:
      if (o.constraint.axis_center)
        k["center"] = {o.constraint.axis_center->x(), o.constraint.axis_center->y()};
      break;
    default:
      break;
  }
  j["constraint"] = k;
  if (o.markers.automatic) {
    j["markers"] = "auto";
  } else {
    ordered_json m = ordered_json::array();
    for (const auto& p : o.markers.points) m.push_back({p.x(), p.y()});
    j["markers"] = m;
  }
  return j;
}

}  // namespace

std::string SceneToJsonText(const Scene& s) {
  ordered_json j;
  j["format"] = kFormat;
  j["name"] = s.name;
  j["floor"] = {{"size", {s.floor.size.x(), s.floor.size.y()}}, {"friction", s.floor.friction}};
  j["objects"] = ordered_json::array();
  for (const auto& o : s.objects) j["objects"].push_back(ObjectJson(o));
  const auto& d = s.devices;
  j["devices"] = {{"range_sensor",
                   {{"width", d.range_sensor.width},
                    {"height", d.range_sensor.height},
                    {"noise_m", d.range_sensor.noise_m},
                    {"dropout", d.range_sensor.dropout}}},
                  {"camera",
                   {{"width", d.camera.width},
                    {"height", d.camera.height},
                    {"noise_dn", d.camera.noise_dn},
                    {"blur_px", d.camera.blur_px}}},
                  {"manipulator",
                   {{"max_force_n", d.manipulator.max_force_n},
                    {"push_distance_m", d.manipulator.push_distance_m},
                    {"push_speed_m_s", d.manipulator.push_speed_m_s}}}};
  if (d.faults.Any()) {
    ordered_json f;
    f["occluded_marks"] = d.faults.occluded_marks;
    f["slipping_finger"] = d.faults.slipping_finger;
    f["timeout"] = ordered_json::array();
    if (d.faults.range_sensor_timeout) f["timeout"].push_back("range_sensor");
    if (d.faults.camera_timeout) f["timeout"].push_back("camera");
    if (d.faults.manipulator_timeout) f["timeout"].push_back("manipulator");
    j["devices"]["faults"] = f;
  }
  if (s.seed) j["seed"] = *s.seed;
  return j.dump(2) + "\n";
}

void WriteSceneFile(const Scene& s, const std::string& path) {
  const std::string text = SceneToJsonText(s);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(tmp + ": cannot open for writing");
    out << text;
    if (!out.flush()) throw std::runtime_error(tmp + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    throw std::runtime_error(path + ": cannot replace file");
  }
}

}  // namespace hv::scene
