#include "solver/model/model_export.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "solver/model/physical_defaults.h"

namespace hv::model {
namespace {

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}
std::string Xyz(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

// XML comments may not hold "--".
std::string Comment(std::string text) {
  for (std::size_t at; (at = text.find("--")) != std::string::npos;) text.replace(at, 2, "- -");
  return "<!-- " + text + " -->";
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// One object as a rigid link: its frame sits on its contact plane (under the
// centroid, or at the axis centre for an axis object, so that the joint
// turns about the frame's origin), world-aligned at the model's pose.
struct Link {
  const Node* node = nullptr;
  const Arc* arc = nullptr;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();      // world
  Eigen::Vector3d box_centre = Eigen::Vector3d::Zero();  // link frame
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();
  double mass = 0.0;
  bool mass_default = false;
  double friction = kDefaultFriction;
  std::string friction_source = "default";
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  // principal, about the box centre
};

std::vector<Link> LinksOf(const Model& m) {
  std::vector<Link> links;
  for (const auto& n : m.nodes) {
    if (n.kind != NodeKind::kObject) continue;
    Link l;
    l.node = &n;
    l.arc = m.SupportOf(n.id);
    if (!l.arc) throw std::invalid_argument("node " + n.id + ": no support arc");
    const double base = l.arc->contact_height.value_or(n.bbox_min.z());
    l.origin = {n.centroid.x(), n.centroid.y(), base};
    if (l.arc->constraint.type == ConstraintType::kAxis)
      l.origin.head<2>() = l.arc->constraint.center;
    const Eigen::Vector3d lo(n.bbox_min.x(), n.bbox_min.y(), base);
    const Eigen::Vector3d hi(n.bbox_max.x(), n.bbox_max.y(), n.top_height);
    l.box_size = (hi - lo).cwiseMax(1e-4);
    l.box_centre = 0.5 * (lo + hi) - l.origin;
    const double volume = n.volume > 0 ? n.volume : l.box_size.prod();
    l.mass_default = !n.mass;
    l.mass = n.mass.value_or(kDefaultDensityKgM3 * volume);
    const Eigen::Vector3d s2 = l.box_size.cwiseProduct(l.box_size);
    l.inertia = l.mass / 12.0 * Eigen::Vector3d(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
    if (n.friction) {
      l.friction = *n.friction;
      l.friction_source = "model";
    } else if (l.arc->constraint.friction_weight_n && l.mass > 0) {
      l.friction = *l.arc->constraint.friction_weight_n / (l.mass * kGravityM_S2);
      l.friction_source = "friction_weight_n over the mass";
    }
    links.push_back(l);
  }
  return links;
}

const Link* Find(const std::vector<Link>& links, const std::string& id) {
  for (const auto& l : links)
    if (l.node->id == id) return &l;
  return nullptr;
}

Eigen::Vector3d ParentOrigin(const std::vector<Link>& links, const Link& l) {
  const Link* p = Find(links, l.arc->parent);
  return p ? p->origin : Eigen::Vector3d::Zero();
}

std::string Provenance(const Link& l) {
  std::ostringstream os;
  os << l.node->id << ": " << ToString(l.arc->constraint.type) << " on " << l.arc->parent
     << ", confidence " << Num(l.arc->constraint.confidence) << "; mass " << Num(l.mass) << " kg"
     << (l.mass_default ? " (default: volume x density)" : " (model estimate)") << "; friction "
     << Num(l.friction) << " (" << l.friction_source << ")";
  if (l.arc->constraint.reason) os << "; " << *l.arc->constraint.reason;
  return Comment(os.str());
}

}  // namespace

std::string ModelToUrdf(const Model& m) {
  const std::vector<Link> links = LinksOf(m);
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << Comment("hv-model/1 scene \"" + m.scene + "\" version " + std::to_string(m.version) +
                (m.complete ? ", complete" : ", incomplete (unknown arcs are fixed joints)"))
     << "\n<robot name=\"" << Escape(m.scene.empty() ? "scene" : m.scene) << "\">\n"
     << "  " << Comment("FL: the floor, the world frame") << "\n  <link name=\"FL\"/>\n";
  for (const auto& l : links) {
    const std::string box = "<geometry><box size=\"" + Xyz(l.box_size) + "\"/></geometry>";
    os << "  " << Provenance(l) << "\n"
       << "  <link name=\"" << Escape(l.node->id) << "\">\n"
       << "    <inertial>\n      <origin xyz=\"" << Xyz(l.box_centre) << "\" rpy=\"0 0 0\"/>\n"
       << "      <mass value=\"" << Num(l.mass) << "\"/>\n"
       << "      <inertia ixx=\"" << Num(l.inertia.x()) << "\" ixy=\"0\" ixz=\"0\" iyy=\""
       << Num(l.inertia.y()) << "\" iyz=\"0\" izz=\"" << Num(l.inertia.z()) << "\"/>\n"
       << "    </inertial>\n"
       << "    <visual>\n      <origin xyz=\"" << Xyz(l.box_centre) << "\"/>\n      " << box
       << "\n    </visual>\n"
       << "    <collision>\n      <origin xyz=\"" << Xyz(l.box_centre) << "\"/>\n      " << box
       << "\n    </collision>\n  </link>\n";
    const Constraint& k = l.arc->constraint;
    std::string type = "fixed";
    switch (k.type) {
      case ConstraintType::kFree:
      case ConstraintType::kBounded:
        type = "planar";
        break;
      case ConstraintType::kRail:
        type = "prismatic";
        break;
      case ConstraintType::kAxis:
        type = "continuous";
        break;
      case ConstraintType::kFixed:
      case ConstraintType::kUnknown:
        break;
    }
    os << "  <joint name=\"" << Escape(l.arc->parent + "_to_" + l.node->id) << "\" type=\"" << type
       << "\">\n"
       << "    <parent link=\"" << Escape(l.arc->parent) << "\"/>\n    <child link=\""
       << Escape(l.node->id) << "\"/>\n"
       << "    <origin xyz=\"" << Xyz(l.origin - ParentOrigin(links, l)) << "\" rpy=\"0 0 0\"/>\n";
    if (k.type == ConstraintType::kRail) {
      os << "    <axis xyz=\"" << Num(k.direction.x()) << " " << Num(k.direction.y()) << " 0\"/>\n";
      if (k.rail_limits)
        os << "    <limit lower=\"" << Num(k.rail_limits->lo) << "\" upper=\""
           << Num(k.rail_limits->hi) << "\" effort=\"100\" velocity=\"1\"/>\n";
      else
        os << "    " << Comment("no limits observed: the floor's extent stands in") << "\n"
           << "    <limit lower=\"-1\" upper=\"1\" effort=\"100\" velocity=\"1\"/>\n";
    } else if (k.type == ConstraintType::kAxis || k.type == ConstraintType::kFree ||
               k.type == ConstraintType::kBounded) {
      os << "    <axis xyz=\"0 0 1\"/>\n";
    }
    if (k.type == ConstraintType::kBounded)
      os << "    "
         << Comment("bounded: x offset in [" + Num(k.limits_x.lo) + ", " + Num(k.limits_x.hi) +
                    "], y offset in [" + Num(k.limits_y.lo) + ", " + Num(k.limits_y.hi) +
                    "] m (URDF planar joints carry no limits)")
         << "\n";
    if (k.type != ConstraintType::kFixed && k.type != ConstraintType::kUnknown)
      os << "    <dynamics damping=\"0\" friction=\"" << Num(l.friction * l.mass * kGravityM_S2)
         << "\"/>\n";
    os << "  </joint>\n";
  }
  for (const auto& a : m.arcs)
    if (a.kind == ArcKind::kAdjacent)
      os << "  " << Comment("adjacent: " + a.a + " and " + a.b + " touch side by side") << "\n";
  os << "</robot>\n";
  return os.str();
}

std::string ModelToSdf(const Model& m) {
  const std::vector<Link> links = LinksOf(m);
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n"
     << Comment("hv-model/1 scene \"" + m.scene + "\" version " + std::to_string(m.version) +
                (m.complete ? ", complete" : ", incomplete (unknown arcs are fixed joints)"))
     << "\n<sdf version=\"1.7\">\n  <model name=\"" << Escape(m.scene.empty() ? "scene" : m.scene)
     << "\">\n"
     << "    " << Comment("FL: the floor") << "\n"
     << "    <link name=\"FL\">\n      <collision name=\"floor\"><geometry><plane><normal>0 0 "
        "1</normal><size>4 4</size></plane></geometry></collision>\n    </link>\n"
     << "    <joint name=\"world_to_FL\" type=\"fixed\"><parent>world</parent><child>FL</child>"
        "</joint>\n";
  for (const auto& l : links) {
    const std::string box = "<geometry><box><size>" + Xyz(l.box_size) + "</size></box></geometry>";
    const std::string at = "<pose>" + Xyz(l.box_centre) + " 0 0 0</pose>";
    os << "    " << Provenance(l) << "\n"
       << "    <link name=\"" << Escape(l.node->id) << "\">\n"
       << "      <pose>" << Xyz(l.origin) << " 0 0 0</pose>\n"
       << "      <inertial>\n        " << at << "\n        <mass>" << Num(l.mass) << "</mass>\n"
       << "        <inertia><ixx>" << Num(l.inertia.x()) << "</ixx><ixy>0</ixy><ixz>0</ixz><iyy>"
       << Num(l.inertia.y()) << "</iyy><iyz>0</iyz><izz>" << Num(l.inertia.z())
       << "</izz></inertia>\n      </inertial>\n"
       << "      <collision name=\"box\">\n        " << at << "\n        " << box << "\n"
       << "        <surface><friction><ode><mu>" << Num(l.friction) << "</mu><mu2>"
       << Num(l.friction) << "</mu2></ode></friction></surface>\n      </collision>\n"
       << "      <visual name=\"box\">\n        " << at << "\n        " << box
       << "\n      </visual>\n    </link>\n";
    const Constraint& k = l.arc->constraint;
    const std::string name = Escape(l.arc->parent + "_to_" + l.node->id);
    const std::string ends =
        "<parent>" + Escape(l.arc->parent) + "</parent><child>" + Escape(l.node->id) + "</child>";
    switch (k.type) {
      case ConstraintType::kFree:
      case ConstraintType::kBounded:
        os << "    "
           << Comment(l.node->id + " is " + std::string(ToString(k.type)) +
                      ": a floating link resting on " + l.arc->parent +
                      " (SDF has no planar joint)" +
                      (k.type == ConstraintType::kBounded
                           ? "; x offset in [" + Num(k.limits_x.lo) + ", " + Num(k.limits_x.hi) +
                                 "], y offset in [" + Num(k.limits_y.lo) + ", " +
                                 Num(k.limits_y.hi) + "] m"
                           : ""))
           << "\n";
        break;
      case ConstraintType::kRail: {
        const double lo = k.rail_limits ? k.rail_limits->lo : -1.0;
        const double hi = k.rail_limits ? k.rail_limits->hi : 1.0;
        os << "    <joint name=\"" << name << "\" type=\"prismatic\">" << ends
           << "\n      <axis><xyz expressed_in=\"__model__\">" << Num(k.direction.x()) << " "
           << Num(k.direction.y()) << " 0</xyz><limit><lower>" << Num(lo) << "</lower><upper>"
           << Num(hi) << "</upper></limit><dynamics><friction>"
           << Num(l.friction * l.mass * kGravityM_S2) << "</friction></dynamics></axis>\n"
           << "    </joint>\n";
        break;
      }
      case ConstraintType::kAxis:
        os << "    <joint name=\"" << name << "\" type=\"revolute\">" << ends
           << "\n      <axis><xyz>0 0 1</xyz><limit><lower>-1e16</lower><upper>1e16</upper>"
              "</limit></axis>\n    </joint>\n";
        break;
      case ConstraintType::kFixed:
      case ConstraintType::kUnknown:
        os << "    <joint name=\"" << name << "\" type=\"fixed\">" << ends << "</joint>\n";
        break;
    }
  }
  for (const auto& a : m.arcs)
    if (a.kind == ArcKind::kAdjacent)
      os << "    " << Comment("adjacent: " + a.a + " and " + a.b + " touch side by side") << "\n";
  os << "  </model>\n</sdf>\n";
  return os.str();
}

}  // namespace hv::model
