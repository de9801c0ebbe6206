// Internal strict-XML helpers (pugixml): locations as "line L, column C", unknown attributes
// rejected with the allowed list.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <pugixml.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "hemline/core/error.hpp"

namespace hemline::filter::xml {

/// Line and column of byte offsets in one text, each found by a binary search over the line
/// starts (built once: a file of many nodes is not scanned once per node).
class LineIndex {
 public:
  explicit LineIndex(std::string_view text) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') starts_.push_back(i + 1);
  }
  /// 1-based line of `offset`.
  std::size_t line(std::size_t offset) const {
    return static_cast<std::size_t>(std::upper_bound(starts_.begin(), starts_.end(), offset) -
                                    starts_.begin());
  }
  std::string where(std::size_t offset) const {
    const std::size_t l = line(offset);
    return to_message("line ", l, ", column ", offset - starts_[l - 1] + 1);
  }

 private:
  std::vector<std::size_t> starts_;
};

inline std::string where(std::string_view text, std::size_t offset) {
  return LineIndex(text.substr(0, std::min(offset, text.size()))).where(offset);
}

/// Location of a node: for elements, the position of their '<' (pugixml's offset points at the
/// name); for other nodes, their start.
inline std::size_t node_offset(const pugi::xml_node& n) {
  auto off = static_cast<std::size_t>(n.offset_debug());
  if (n.type() == pugi::node_element && off > 0) --off;
  return off;
}
inline std::string where(std::string_view text, const pugi::xml_node& n) {
  return where(text, node_offset(n));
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
