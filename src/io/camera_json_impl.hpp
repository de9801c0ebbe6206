// Internal: camera <-> nlohmann::json, shared by camera_json.cpp and sequence.cpp.
#pragma once

#include "hemline/core/camera.hpp"
#include "hemline/io/json.hpp"

namespace hemline::io::detail {
using namespace hemline::io::strict;  // io's own code reads JSON through detail:: too
Camera camera_from_json(const json& j, const std::string& where);
json camera_to_json_value(const Camera& c);
}  // namespace hemline::io::detail
