// Settings records and overrides from one field list per struct (visit_fields): fields_to_json
// writes every field by name; fields_from_json sets the fields a JSON object names (nested
// objects for nested structs), rejecting unknown keys and wrong types with the key's path.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <concepts>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "hemline/core/error.hpp"
#include "hemline/core/image.hpp"
#include "hemline/detect/fields.hpp"
#include "hemline/head/fit.hpp"
#include "hemline/sim/garment.hpp"

namespace hemline::task::fields {

using nlohmann::json;

template <class T>
concept Visitable = requires(T& t) {
  visit_fields(t, [](const char*, auto&) {});
};

// Enum names: to_string / a parser per enum used in settings.
inline void parse_enum(const std::string& s, sim::GarmentKind& e) {
  e = sim::garment_kind(s);
}
inline void parse_enum(const std::string& s, detect::OpeningEnd& e) {
  e = detect::parse_opening_end(s);
}
inline void parse_enum(const std::string& s, detect::EdgeHeight& e) {
  e = detect::parse_edge_height(s);
}
inline void parse_enum(const std::string& s, head::HeadLoss& e) {
  e = head::parse_head_loss(s);
}

// Every overload declared before the definitions, so that each finds the others.
template <class T>
json to_value(const T& x);
template <class T>
json to_value(const std::optional<T>& x);
template <class T>
json to_value(const std::vector<T>& x);
inline json to_value(const std::map<std::string, double>& m);
template <class T>
void from_value(T& x, const json& j, const std::string& at);
template <class T>
void from_value(std::optional<T>& x, const json& j, const std::string& at);
template <class T>
void from_value(std::vector<T>& x, const json& j, const std::string& at);
inline void from_value(std::map<std::string, double>& m, const json& j, const std::string& at);

template <class T>
json to_value(const T& x) {
  if constexpr (Visitable<const T>) {
    json o = json::object();
    visit_fields(x, [&](const char* name, const auto& f) { o[name] = to_value(f); });
    return o;
  } else if constexpr (std::is_enum_v<T>) {
    using hemline::detect::to_string;
    using hemline::head::to_string;
    using hemline::sim::to_string;
    return json(std::string(to_string(x)));
  } else if constexpr (std::is_same_v<T, PixelBox>) {
    return json{x.u0, x.v0, x.u1, x.v1};
  } else if constexpr (requires {
                         typename T::Scalar;
                         T::RowsAtCompileTime;
                       }) {
    json a = json::array();
    for (int i = 0; i < x.size(); ++i) a.push_back(x[i]);
    return a;
  } else {
    return json(x);
  }
}
template <class T>
json to_value(const std::optional<T>& x) {
  return x ? to_value(*x) : json();
}
template <class T>
json to_value(const std::vector<T>& x) {
  json a = json::array();
  for (const auto& e : x) a.push_back(to_value(e));
  return a;
}
inline json to_value(const std::map<std::string, double>& m) {
  json o = json::object();
  for (const auto& [k, v] : m) o[k] = v;
  return o;
}

template <class S>
std::string fields_to_json(const S& s, int indent = 1) {
  return to_value(s).dump(indent);
}

inline void expect(bool ok, const std::string& at, const char* what) {
  require(ok, at, ": expected ", what);
}

template <class T>
void from_value(std::optional<T>& x, const json& j, const std::string& at) {
  if (j.is_null()) {
    x.reset();
    return;
  }
  T v = x.value_or(T{});
  from_value(v, j, at);
  x = v;
}
template <class T>
void from_value(std::vector<T>& x, const json& j, const std::string& at) {
  expect(j.is_array(), at, "an array");
  std::vector<T> out(j.size());
  for (std::size_t i = 0; i < j.size(); ++i)
    from_value(out[i], j[i], at + "[" + std::to_string(i) + "]");
  x = std::move(out);
}
inline void from_value(std::map<std::string, double>& m, const json& j, const std::string& at) {
  expect(j.is_object(), at, "an object of numbers");
  std::map<std::string, double> out;
  for (const auto& [k, v] : j.items()) {
    expect(v.is_number(), at + "." + k, "a number");
    out[k] = v.get<double>();
  }
  m = std::move(out);
}

template <class T>
void from_value(T& x, const json& j, const std::string& at) {
  if constexpr (Visitable<T>) {
    expect(j.is_object(), at, "an object");
    std::vector<std::string> names;
    visit_fields(x, [&](const char* name, auto& f) {
      names.emplace_back(name);
      if (j.contains(name)) from_value(f, j.at(name), at.empty() ? name : at + "." + name);
    });
    for (const auto& [k, v] : j.items()) {
      bool known = false;
      for (const auto& n : names) known = known || n == k;
      if (!known) {
        std::string all;
        for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
        fail(at.empty() ? std::string("settings") : at, ": unknown key '", k, "'; allowed: ", all);
      }
    }
  } else if constexpr (std::is_enum_v<T>) {
    expect(j.is_string(), at, "a name (string)");
    try {
      parse_enum(j.get<std::string>(), x);
    } catch (const InvalidArgument& e) {
      fail(at, ": ", e.what());
    }
  } else if constexpr (std::is_same_v<T, bool>) {
    expect(j.is_boolean(), at, "true or false");
    x = j.get<bool>();
  } else if constexpr (std::is_same_v<T, std::string>) {
    expect(j.is_string(), at, "a string");
    x = j.get<std::string>();
  } else if constexpr (std::is_same_v<T, PixelBox>) {
    expect(j.is_array() && j.size() == 4, at, "[u0, v0, u1, v1] (4 integers)");
    int v[4];
    for (int i = 0; i < 4; ++i) from_value(v[i], j[static_cast<std::size_t>(i)], at);
    x = PixelBox{v[0], v[1], v[2], v[3]};
  } else if constexpr (requires {
                         typename T::Scalar;
                         T::RowsAtCompileTime;
                       }) {
    constexpr int n = T::RowsAtCompileTime;
    expect(j.is_array() && j.size() == static_cast<std::size_t>(n), at,
           (std::string("an array of ") + std::to_string(n) + " numbers").c_str());
    for (int i = 0; i < n; ++i) {
      const json& e = j[static_cast<std::size_t>(i)];
      expect(e.is_number(), at + "[" + std::to_string(i) + "]", "a number");
      x[i] = e.get<double>();
    }
  } else if constexpr (std::is_integral_v<T>) {
    expect(j.is_number_integer(), at, "an integer");
    if constexpr (std::is_signed_v<T>) {
      const std::int64_t v = j.get<std::int64_t>();
      require(v >= std::numeric_limits<T>::min() && v <= std::numeric_limits<T>::max(), at, ": ", v,
              " is out of range");
      x = static_cast<T>(v);
    } else {
      require(j.is_number_unsigned(), at, ": ", j.dump(), " must be >= 0");
      const std::uint64_t v = j.get<std::uint64_t>();
      require(v <= std::numeric_limits<T>::max(), at, ": ", v, " is out of range");
      x = static_cast<T>(v);
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    expect(j.is_number(), at, "a number");
    x = j.get<T>();
  } else {
    static_assert(sizeof(T) == 0, "from_value: unsupported field type");
  }
}

/// Parses `text` (an object) and sets the fields it names.
template <class S>
void fields_from_json(S& s, const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(source, ": not JSON: ", e.what());
  }
  try {
    from_value(s, j, "");
  } catch (const InvalidArgument& e) {
    fail(source, ": ", e.what());
  }
}

}  // namespace hemline::task::fields
