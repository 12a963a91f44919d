#pragma once
// The relational constraint graph as Graphviz DOT (the paper's Fig. 6/10):
// support arcs downward from FL labelled with their constraint, adjacency as
// two-headed dashed arcs, free arcs to FREE dotted.

#include <string>

#include "solver/model/model.h"

namespace hv::model {

std::string ModelToDot(const Model& model);

}  // namespace hv::model
