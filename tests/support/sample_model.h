#pragma once
// A model that uses every node and arc kind, every constraint class and push
// evidence: the fixture for format, codec and transport round trips.

#include "solver/model/model.h"

namespace hv::testing {

model::Model RichModel();

}  // namespace hv::testing
