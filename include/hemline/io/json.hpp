// Strict JSON reading for hemline's input files (camera, scene, script, template JSON): unknown
// keys are errors, types are checked, and every message names where (file and key).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>

#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"

namespace hemline::io::strict {

using nlohmann::json;

inline json parse_json(std::string_view text, const std::string& source) {
  try {
    return json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    fail(source, ": malformed JSON at byte ", e.byte, ": ", e.what());
  } catch (const json::exception& e) {  // e.g. a number out of range (1e400)
    fail(source, ": malformed JSON: ", e.what());
  }
}

/// @throws InvalidArgument if j is not an object or has a key outside `allowed`.
inline void check_keys(const json& j, std::initializer_list<std::string_view> allowed,
                       const std::string& where) {
  require(j.is_object(), where, ": expected a JSON object, got ", j.type_name());
  for (const auto& [k, v] : j.items()) {
    bool ok = false;
    for (auto a : allowed) ok = ok || k == a;
    if (!ok) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(where, ": unknown key '", k, "'; allowed: ", list);
    }
  }
}

inline const json& need(const json& j, const char* key, const std::string& where) {
  require(j.contains(key), where, ": missing key '", key, "'");
  return j.at(key);
}

inline double get_number(const json& j, const char* key, const std::string& where) {
  const json& v = need(j, key, where);
  require(v.is_number(), where, ": '", key, "' must be a number, got ", v.type_name());
  const double d = v.get<double>();
  require(std::isfinite(d), where, ": '", key, "' must be finite");
  return d;
}

inline int get_int(const json& j, const char* key, const std::string& where) {
  const json& v = need(j, key, where);
  require(v.is_number_integer(), where, ": '", key, "' must be an integer, got ", v.dump());
  const bool fits = v.is_number_unsigned() ? v.get<std::uint64_t>() <= 2147483647ULL
                                           : v.get<std::int64_t>() >= -2147483648LL &&
                                                 v.get<std::int64_t>() <= 2147483647LL;
  require(fits, where, ": '", key, "' = ", v.dump(), " is out of range");
  return v.get<int>();
}

inline std::string get_string(const json& j, const char* key, const std::string& where) {
  const json& v = need(j, key, where);
  require(v.is_string(), where, ": '", key, "' must be a string, got ", v.type_name());
  return v.get<std::string>();
}

template <std::size_t N>
std::array<double, N> get_array(const json& j, const char* key, const std::string& where) {
  const json& v = need(j, key, where);
  require(v.is_array() && v.size() == N, where, ": '", key, "' must be an array of ", N,
          " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    require(v[i].is_number() && std::isfinite(v[i].get<double>()), where, ": '", key, "'[", i,
            "] must be a finite number");
    out[i] = v[i].get<double>();
  }
  return out;
}

inline Eigen::Vector3d get_vec3(const json& j, const char* key, const std::string& where) {
  const auto a = get_array<3>(j, key, where);
  return {a[0], a[1], a[2]};
}

/// The whole text of a JSON (or other text) file; `what` names it in the error.
inline std::string read_text_file(const std::filesystem::path& path, const char* what) {
  check_input_file(path);  // a pipe or device would block or never end
  std::ifstream in(path, std::ios::binary);
  require(in.good(), path.string(), ": cannot open the ", what);
  std::stringstream ss;
  ss << in.rdbuf();
  require(!in.bad(), path.string(), ": read failed");
  return ss.str();
}

}  // namespace hemline::io::strict
