// Internal strict-XML helpers (pugixml): locations as "line L, column C", unknown attributes
// rejected with the allowed list.
#pragma once

#include <Eigen/Core>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <pugixml.hpp>
#include <string>
#include <string_view>

#include "hemline/core/error.hpp"

namespace hemline::filter::xml {

inline std::string where(std::string_view text, std::size_t offset) {
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return to_message("line ", line, ", column ", col);
}

/// Location of a node: for elements, the position of their '<' (pugixml's offset points at the
/// name); for other nodes, their start.
inline std::string where(std::string_view text, const pugi::xml_node& n) {
  auto off = static_cast<std::size_t>(n.offset_debug());
  if (n.type() == pugi::node_element && off > 0) --off;
  return where(text, off);
}

/// Parses `text` (named `src` in errors) into `doc` and returns its root element.
/// @throws InvalidArgument on malformed XML (with line and column) or another root element.
inline pugi::xml_node load(pugi::xml_document& doc, const std::string& text, const std::string& src,
                           const char* root_name) {
  const auto r = doc.load_buffer(text.data(), text.size());
  if (!r)
    fail(src, ": ", where(text, static_cast<std::size_t>(r.offset)),
         ": malformed XML: ", r.description());
  const pugi::xml_node root = doc.document_element();
  require(std::string(root.name()) == root_name, src, ": root element must be <", root_name,
          ">, got <", root.name(), ">");
  return root;
}

inline void check_attributes(const pugi::xml_node& n,
                             std::initializer_list<std::string_view> allowed,
                             const std::string& w) {
  for (const auto& a : n.attributes()) {
    bool ok = false;
    for (auto s : allowed) ok = ok || s == a.name();
    if (!ok) {
      std::string list;
      for (auto s : allowed) list += (list.empty() ? "" : ", ") + std::string(s);
      fail(w, ": <", n.name(), "> has unknown attribute '", a.name(),
           "'; allowed: ", list.empty() ? std::string("none") : list);
    }
  }
}

inline std::string required(const pugi::xml_node& n, const char* attr, const std::string& w) {
  const auto a = n.attribute(attr);
  require(a, w, ": <", n.name(), "> needs attribute '", attr, "'");
  return a.value();
}

inline double number(const pugi::xml_node& n, const char* attr, const std::string& w) {
  const std::string s = required(n, attr, w);
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  require(r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(v), w, ": <",
          n.name(), "> ", attr, "=\"", s, "\" is not a finite number");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> vec(const pugi::xml_node& n, const char* attr, const std::string& w) {
  const std::string s = required(n, attr, w);
  Eigen::Matrix<double, N, 1> out;
  const char* p = s.data();
  const char* e = s.data() + s.size();
  for (int i = 0; i < N; ++i) {
    while (p < e && (*p == ' ' || *p == '\t' || *p == ',')) ++p;
    auto r = std::from_chars(p, e, out[i]);
    require(r.ec == std::errc() && std::isfinite(out[i]), w, ": <", n.name(), "> ", attr, "=\"", s,
            "\" must hold ", N, " finite numbers");
    p = r.ptr;
  }
  while (p < e && (*p == ' ' || *p == '\t')) ++p;
  require(p == e, w, ": <", n.name(), "> ", attr, "=\"", s, "\" must hold exactly ", N, " numbers");
  return out;
}

}  // namespace hemline::filter::xml
