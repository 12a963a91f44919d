#include "server/dds/model_codec.h"

#include <cstring>

#include "solver/core/format_error.h"
#include "solver/model/model_json.h"

namespace hv::dds {
namespace {

// Sequences: allocated with dds_alloc so that dds_sample_free releases them.
template <typename Seq, typename Elem>
void AllocSeq(Seq* seq, std::size_t n) {
  seq->_length = seq->_maximum = static_cast<uint32_t>(n);
  seq->_buffer = n ? static_cast<Elem*>(dds_alloc(sizeof(Elem) * n)) : nullptr;
  if (n) std::memset(seq->_buffer, 0, sizeof(Elem) * n);
  seq->_release = true;
}

char* Str(const std::string& s) { return dds_string_dup(s.c_str()); }
std::string Str(const char* s) { return s ? std::string(s) : std::string(); }

hv_msg_Vec2 V2(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
hv_msg_Vec3 V3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector2d V2(const hv_msg_Vec2& v) { return {v.x, v.y}; }
Eigen::Vector3d V3(const hv_msg_Vec3& v) { return {v.x, v.y, v.z}; }
hv_msg_OptionalDouble Opt(const std::optional<double>& x) {
  return {x.has_value(), x.value_or(0.0)};
}
std::optional<double> Opt(const hv_msg_OptionalDouble& x) {
  return x.valid ? std::optional<double>(x.value) : std::nullopt;
}
hv_msg_Interval Iv(const Interval& i) { return {i.lo, i.hi}; }
Interval Iv(const hv_msg_Interval& i) { return {i.lo, i.hi}; }

void PolyToIdl(const Polygon2& p, dds_sequence_hv_msg_Vec2* out) {
  AllocSeq<dds_sequence_hv_msg_Vec2, hv_msg_Vec2>(out, p.size());
  for (std::size_t i = 0; i < p.size(); ++i) out->_buffer[i] = V2(p[i]);
}
Polygon2 PolyFromIdl(const dds_sequence_hv_msg_Vec2& s) {
  Polygon2 p;
  for (uint32_t i = 0; i < s._length; ++i) p.push_back(V2(s._buffer[i]));
  return p;
}

hv_msg_Motion2 MotionToIdl(const model::Motion2& m) {
  return {m.theta, V2(m.t), Opt(m.rms_residual_m)};
}
model::Motion2 MotionFromIdl(const hv_msg_Motion2& m) {
  model::Motion2 out;
  out.theta = m.theta;
  out.t = V2(m.t);
  out.rms_residual_m = Opt(m.rms_residual_m);
  return out;
}

// The IDL enums list the classes in the order of hv::ConstraintType.
static_assert(hv_msg_CONSTRAINT_UNKNOWN == static_cast<int>(ConstraintType::kUnknown));
static_assert(hv_msg_CONSTRAINT_FIXED == static_cast<int>(ConstraintType::kFixed));
static_assert(hv_msg_NODE_OBJECT == static_cast<int>(model::NodeKind::kObject));
static_assert(hv_msg_ARC_FREE == static_cast<int>(model::ArcKind::kFree));

// The integer in an enum field of a received sample, read without loading
// it as the enum type (a value outside the enum is undefined behaviour).
template <typename Enum>
int RawEnum(const Enum& e) {
  static_assert(sizeof(Enum) == sizeof(int32_t));
  int32_t raw = 0;
  std::memcpy(&raw, &e, sizeof raw);
  return raw;
}

}  // namespace

IdlModel::IdlModel() { std::memset(&msg_, 0, sizeof msg_); }

IdlModel::~IdlModel() { dds_sample_free(&msg_, &hv_msg_Model_desc, DDS_FREE_CONTENTS); }

void ToIdl(const model::Model& m, IdlModel* out) { ToIdl(m, out->get()); }

void ToIdl(const model::Model& m, hv_msg_Model* out) {
  hv_msg_Model& msg = *out;
  msg.scene = Str(m.scene);
  msg.version = m.version;
  msg.complete = m.complete;
  AllocSeq<dds_sequence_hv_msg_Node, hv_msg_Node>(&msg.nodes, m.nodes.size());
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    const model::Node& n = m.nodes[i];
    hv_msg_Node& o = msg.nodes._buffer[i];
    o.id = Str(n.id);
    o.kind = static_cast<hv_msg_NodeKind>(n.kind);
    o.centroid = V3(n.centroid);
    o.bbox_min = V3(n.bbox_min);
    o.bbox_max = V3(n.bbox_max);
    o.top_height = n.top_height;
    o.volume = n.volume;
    PolyToIdl(n.footprint, &o.footprint);
    o.mass = Opt(n.mass);
    o.friction = Opt(n.friction);
    AllocSeq<dds_sequence_hv_msg_Vec3, hv_msg_Vec3>(&o.markers, n.markers.size());
    for (std::size_t k = 0; k < n.markers.size(); ++k) o.markers._buffer[k] = V3(n.markers[k]);
  }
  AllocSeq<dds_sequence_hv_msg_Arc, hv_msg_Arc>(&msg.arcs, m.arcs.size());
  for (std::size_t i = 0; i < m.arcs.size(); ++i) {
    const model::Arc& a = m.arcs[i];
    hv_msg_Arc& o = msg.arcs._buffer[i];
    o.kind = static_cast<hv_msg_ArcKind>(a.kind);
    o.parent = Str(a.parent);
    o.child = Str(a.child);
    o.a = Str(a.a);
    o.b = Str(a.b);
    const model::Constraint& k = a.constraint;
    o.constraint.type = static_cast<hv_msg_ConstraintType>(k.type);
    o.constraint.confidence = k.confidence;
    o.constraint.direction = V2(k.direction);
    o.constraint.has_rail_limits = k.rail_limits.has_value();
    o.constraint.rail_limits = Iv(k.rail_limits.value_or(Interval{}));
    o.constraint.center = V2(k.center);
    o.constraint.limits_x = Iv(k.limits_x);
    o.constraint.limits_y = Iv(k.limits_y);
    o.constraint.reason = Str(k.reason.value_or(""));
    o.constraint.friction_weight_n = Opt(k.friction_weight_n);
    o.contact_height = Opt(a.contact_height);
    PolyToIdl(a.contact_polygon, &o.contact_polygon);
    o.has_free_space = a.free_space.has_value();
    PolyToIdl(a.free_space.value_or(Polygon2{}), &o.free_space);
    AllocSeq<dds_sequence_hv_msg_PushEvidence, hv_msg_PushEvidence>(&o.pushes, a.pushes.size());
    for (std::size_t p = 0; p < a.pushes.size(); ++p) {
      const model::PushEvidence& e = a.pushes[p];
      hv_msg_PushEvidence& q = o.pushes._buffer[p];
      q.point = V3(e.point);
      q.direction = V2(e.direction);
      q.distance = e.distance;
      q.peak_force_n = Opt(e.peak_force_n);
      q.motion = MotionToIdl(e.motion);
      q.has_relative_motion = e.relative_motion.has_value();
      q.relative_motion = MotionToIdl(e.relative_motion.value_or(model::Motion2{}));
    }
  }
}

model::Model FromIdl(const hv_msg_Model& msg, const std::string& source) {
  // A sample from the network may carry any integer in an enum field.
  auto check_enum = [&](int value, int max, const std::string& path) {
    if (value < 0 || value > max) {
      throw FormatError(source, path, "enum value " + std::to_string(value) + " is out of range");
    }
  };
  model::Model m;
  m.scene = Str(msg.scene);
  m.version = msg.version;
  m.complete = msg.complete;
  for (uint32_t i = 0; i < msg.nodes._length; ++i) {
    const hv_msg_Node& o = msg.nodes._buffer[i];
    check_enum(RawEnum(o.kind), hv_msg_NODE_OBJECT, "/nodes/" + std::to_string(i) + "/kind");
    model::Node n;
    n.id = Str(o.id);
    n.kind = static_cast<model::NodeKind>(o.kind);
    if (n.kind == model::NodeKind::kObject) {
      n.centroid = V3(o.centroid);
      n.bbox_min = V3(o.bbox_min);
      n.bbox_max = V3(o.bbox_max);
      n.top_height = o.top_height;
      n.volume = o.volume;
      n.footprint = PolyFromIdl(o.footprint);
      n.mass = Opt(o.mass);
      n.friction = Opt(o.friction);
      for (uint32_t k = 0; k < o.markers._length; ++k)
        n.markers.push_back(V3(o.markers._buffer[k]));
    }
    m.nodes.push_back(std::move(n));
  }
  for (uint32_t i = 0; i < msg.arcs._length; ++i) {
    const hv_msg_Arc& o = msg.arcs._buffer[i];
    check_enum(RawEnum(o.kind), hv_msg_ARC_FREE, "/arcs/" + std::to_string(i) + "/kind");
    check_enum(RawEnum(o.constraint.type), hv_msg_CONSTRAINT_FIXED,
               "/arcs/" + std::to_string(i) + "/constraint/type");
    model::Arc a;
    a.kind = static_cast<model::ArcKind>(o.kind);
    a.parent = Str(o.parent);
    a.child = Str(o.child);
    a.a = Str(o.a);
    a.b = Str(o.b);
    model::Constraint& k = a.constraint;
    k.type = static_cast<ConstraintType>(o.constraint.type);
    k.confidence = o.constraint.confidence;
    k.direction = V2(o.constraint.direction);
    if (o.constraint.has_rail_limits) k.rail_limits = Iv(o.constraint.rail_limits);
    k.center = V2(o.constraint.center);
    k.limits_x = Iv(o.constraint.limits_x);
    k.limits_y = Iv(o.constraint.limits_y);
    const std::string reason = Str(o.constraint.reason);
    if (!reason.empty()) k.reason = reason;
    k.friction_weight_n = Opt(o.constraint.friction_weight_n);
    a.contact_height = Opt(o.contact_height);
    a.contact_polygon = PolyFromIdl(o.contact_polygon);
    if (o.has_free_space) a.free_space = PolyFromIdl(o.free_space);
    for (uint32_t p = 0; p < o.pushes._length; ++p) {
      const hv_msg_PushEvidence& q = o.pushes._buffer[p];
      model::PushEvidence e;
      e.point = V3(q.point);
      e.direction = V2(q.direction);
      e.distance = q.distance;
      e.peak_force_n = Opt(q.peak_force_n);
      e.motion = MotionFromIdl(q.motion);
      if (q.has_relative_motion) e.relative_motion = MotionFromIdl(q.relative_motion);
      a.pushes.push_back(e);
    }
    m.arcs.push_back(std::move(a));
  }
  model::ValidateModel(m, source);
  return m;
}

}  // namespace hv::dds
