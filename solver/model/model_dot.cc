#include "solver/model/model_dot.h"

#include <cstdio>
#include <sstream>

namespace hv::model {

std::string ModelToDot(const Model& m) {
  std::ostringstream os;
  os << "digraph \"" << m.scene << "\" {\n"
     << "  label=\"" << m.scene << " v" << m.version
     << (m.complete ? " (complete)" : " (incomplete)") << "\";\n"
     << "  rankdir=TB; node [fontname=\"Helvetica\"]; edge [fontname=\"Helvetica\", "
        "fontsize=10];\n";
  for (const Node& n : m.nodes) {
    switch (n.kind) {
      case NodeKind::kFloor:
        os << "  \"FL\" [shape=box, style=filled, fillcolor=\"#dddddd\", label=\"FL (floor)\"];\n";
        break;
      case NodeKind::kFreeSpace:
        os << "  \"FREE\" [shape=ellipse, style=dashed, label=\"Free\"];\n";
        break;
      case NodeKind::kObject: {
        char label[160];
        std::snprintf(label, sizeof label, "%s\\ntop %.3f m\\n%.0f cm3, %zu marks", n.id.c_str(),
                      n.top_height, n.volume * 1e6, n.markers.size());
        os << "  \"" << n.id << "\" [shape=circle, label=\"" << label << "\"];\n";
        break;
      }
    }
  }
  for (const Arc& a : m.arcs) {
    switch (a.kind) {
      case ArcKind::kSupport: {
        std::string label(ToString(a.constraint.type));
        if (a.constraint.type != ConstraintType::kUnknown) {
          char c[32];
          std::snprintf(c, sizeof c, " %.2f", a.constraint.confidence);
          label += c;
        }
        os << "  \"" << a.parent << "\" -> \"" << a.child << "\" [label=\"" << label << "\""
           << (a.constraint.type == ConstraintType::kUnknown ? ", color=gray40" : ", penwidth=2")
           << "];\n";
        break;
      }
      case ArcKind::kAdjacent:
        os << "  \"" << a.a << "\" -> \"" << a.b
           << "\" [dir=both, style=dashed, constraint=false, label=\"adjacent\"];\n";
        break;
      case ArcKind::kFree:
        os << "  \"" << a.child << "\" -> \"FREE\" [style=dotted];\n";
        break;
    }
  }
  os << "}\n";
  return os.str();
}

}  // namespace hv::model
