#pragma once
// Pictures of a scan for people: horizontal slices of the volume, and the
// graph rendered by Graphviz when `dot` is installed.

#include <string>
#include <vector>

#include "solver/carve/volume.h"
#include "solver/model/model.h"

namespace hv::scan {

/// Up to `slices` horizontal slices in a grid, one tile per height: free
/// white, body orange, convex edges red, concave edges blue, unknown grey.
/// @throws std::runtime_error when the file cannot be written.
void WriteVolumeSlices(const carve::Volume& volume, const std::string& png_path, int slices = 12);

/// Writes DIR/graph.dot and, when Graphviz's `dot` runs, DIR/graph.svg and
/// DIR/graph.png. Returns the files written.
std::vector<std::string> WriteGraphPictures(const model::Model& model, const std::string& dir);

}  // namespace hv::scan
