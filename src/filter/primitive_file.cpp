#include "hemline/filter/primitive_file.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/output.hpp"
#include "xml_util.hpp"

namespace hemline::filter {

using robot::Primitive;

// ---------------------------------------------------------------------------------------------
namespace {

Primitive from_parts(const std::string& where, const std::string& type, const std::string& desc,
                     const Eigen::Vector3d& pos, const Eigen::Vector4d& q_xyzw,
                     const Eigen::Vector3d& ext) {
  Primitive p;
  try {
    p.type = robot::parse_primitive_type(type);
  } catch (const InvalidArgument& e) {
    fail(where, ": ", e.what());
  }
  const Eigen::Quaterniond q(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  require(q.coeffs().allFinite() && std::abs(q.norm() - 1.0) < 1e-6, where,
          ": quaternion_xyzw must be a unit quaternion (norm ", q.norm(), ")");
  p.X_world_primitive = Eigen::Isometry3d::Identity();
  p.X_world_primitive.linear() = q.normalized().toRotationMatrix();
  p.X_world_primitive.translation() = pos;
  p.extents = ext;
  p.description = desc;
  try {
    p.validate(where);
  } catch (const InvalidArgument& e) {
    throw;
  }
  return p;
}

template <int N>
Eigen::Matrix<double, N, 1> json_vec(const nlohmann::json& j, const char* key,
                                     const std::string& where) {
  require(j.contains(key), where, ": missing key '", key, "'");
  const auto& v = j.at(key);
  require(v.is_array() && v.size() == N, where, ": '", key, "' must be an array of ", N,
          " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    require(v[static_cast<std::size_t>(i)].is_number(), where, ": '", key, "'[", i,
            "] must be a number");
    out[i] = v[static_cast<std::size_t>(i)].get<double>();
  }
  return out;
}

std::vector<Primitive> read_json(const std::string& text, const std::string& src) {
  const nlohmann::json j = io::strict::parse_json(text, src);
  require(j.is_object() && j.contains("primitives") && j.size() == 1, src,
          ": expected an object with the single key 'primitives'");
  const auto& arr = j.at("primitives");
  require(arr.is_array(), src, ": 'primitives' must be an array");
  std::vector<Primitive> out;
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const std::string w = to_message(src, ": primitives[", i, "]");
    const auto& e = arr[i];
    require(e.is_object(), w, ": must be an object");
    for (const auto& [k, v] : e.items())
      require(k == "type" || k == "description" || k == "position" || k == "quaternion_xyzw" ||
                  k == "extents",
              w, ": unknown key '", k,
              "'; allowed: type, description, position, quaternion_xyzw, extents");
    require(e.contains("type") && e.at("type").is_string(), w, ": 'type' must be a string");
    require(e.contains("description") && e.at("description").is_string(), w,
            ": 'description' must be a string");
    const Eigen::Vector4d q = e.contains("quaternion_xyzw") ? json_vec<4>(e, "quaternion_xyzw", w)
                                                            : Eigen::Vector4d(0, 0, 0, 1);
    const std::string type = e.at("type").get<std::string>();
    const Eigen::Vector3d ext =
        type == "halfspace" || type == "plane"
            ? (e.contains("extents") ? json_vec<3>(e, "extents", w) : Eigen::Vector3d::Ones())
            : json_vec<3>(e, "extents", w);
    out.push_back(from_parts(w, type, e.at("description").get<std::string>(),
                             json_vec<3>(e, "position", w), q, ext));
  }
  return out;
}

std::vector<Primitive> read_xml(const std::string& text, const std::string& src) {
  pugi::xml_document doc;
  const pugi::xml_node root = xml::load(doc, text, src, "primitives");
  std::vector<Primitive> out;
  for (const auto& n : root.children()) {
    if (n.type() != pugi::node_element) continue;
    const std::string w = src + ": " + xml::where(text, n);
    require(std::string(n.name()) == "primitive", w, ": unknown element <", n.name(),
            ">; allowed: <primitive>");
    xml::check_attributes(n, {"type", "description", "position", "quaternion_xyzw", "extents"}, w);
    const std::string type = xml::required(n, "type", w);
    const Eigen::Vector4d q = n.attribute("quaternion_xyzw") ? xml::vec<4>(n, "quaternion_xyzw", w)
                                                             : Eigen::Vector4d(0, 0, 0, 1);
    const Eigen::Vector3d ext = (type == "halfspace" || type == "plane") && !n.attribute("extents")
                                    ? Eigen::Vector3d::Ones()
                                    : xml::vec<3>(n, "extents", w);
    out.push_back(from_parts(w, type, xml::required(n, "description", w),
                             xml::vec<3>(n, "position", w), q, ext));
  }
  return out;
}

}  // namespace

std::vector<Primitive> read_primitives(const std::filesystem::path& path) {
  const std::string text_ = io::strict::read_text_file(path, "primitives file");
  const std::string text = text_;
  const auto first = text.find_first_not_of(" \t\r\n");
  require(first != std::string::npos, path.string(), ": file is empty");
  if (text[first] == '<') return read_xml(text, path.string());
  return read_json(text, path.string());
}

void write_primitives_json(const std::filesystem::path& path, const std::vector<Primitive>& prims) {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& p : prims) {
    const Eigen::Quaterniond q(p.X_world_primitive.linear());
    const Eigen::Vector3d t = p.X_world_primitive.translation();
    arr.push_back({{"type", robot::to_string(p.type)},
                   {"description", p.description},
                   {"position", {t.x(), t.y(), t.z()}},
                   {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}},
                   {"extents", {p.extents.x(), p.extents.y(), p.extents.z()}}});
  }
  io::write_file_atomic(path, nlohmann::json{{"primitives", arr}}.dump(1) + "\n");
}

}  // namespace hemline::filter
