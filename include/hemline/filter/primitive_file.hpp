// Primitive files of the semantic point-cloud filter (thesis 4.1.2): the shapes (robot::Primitive,
// the project's one shape vocabulary) that primitive groups match by description, read from JSON
// or XML and written as JSON.
#pragma once

#include <filesystem>
#include <vector>

#include "hemline/robot/primitive.hpp"

namespace hemline::filter {

/// Reads primitives from a JSON file
///   {"primitives": [{"type": "box", "description": "workspace", "position": [x, y, z],
///                    "quaternion_xyzw": [qx, qy, qz, qw], "extents": [ex, ey, ez]}, ...]}
/// or an XML file
///   `<primitives><primitive type="box" description="workspace" position="x y z"`
///   `quaternion_xyzw="qx qy qz qw" extents="ex ey ez"/></primitives>`
/// (quaternion optional, identity by default). @throws InvalidArgument naming file and entry/line.
std::vector<robot::Primitive> read_primitives(const std::filesystem::path& path);
void write_primitives_json(const std::filesystem::path& path,
                           const std::vector<robot::Primitive>& prims);

}  // namespace hemline::filter
