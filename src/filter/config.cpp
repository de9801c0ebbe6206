#include "hemline/filter/config.hpp"

#include <algorithm>
#include <fstream>
#include <limits>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"
#include "hemline/robot/pattern.hpp"
#include "xml_util.hpp"

namespace hemline::filter {

const char* to_string(ActionType t) {
  switch (t) {
    case ActionType::kRemove:
      return "remove";
    case ActionType::kInvalidate:
      return "invalidate";
    case ActionType::kSetPos:
      return "setpos";
    case ActionType::kLabel:
      return "label";
    case ActionType::kColor:
      return "color";
    case ActionType::kIntensity:
      return "intensity";
    case ActionType::kFilterDepthImage:
      return "filterdepthimg";
  }
  return "?";
}

namespace {

// Negation normal form: push negations to the group literals. A literal is (group, positive).
struct Lit {
  int group;
  bool positive;
};

void dnf_rec(const Formula& f, bool negate, std::vector<std::vector<Lit>>& out, std::size_t max) {
  using K = Formula::Kind;
  switch (f.kind) {
    case K::kGroup:
      out = {{Lit{f.group, !negate}}};
      return;
    case K::kNot:
      dnf_rec(f.children[0], !negate, out, max);
      return;
    case K::kAnd:
    case K::kOr: {
      const bool is_or = (f.kind == K::kOr) != negate;  // De Morgan
      if (is_or) {
        out.clear();
        for (const auto& c : f.children) {
          std::vector<std::vector<Lit>> part;
          dnf_rec(c, negate, part, max);
          out.insert(out.end(), part.begin(), part.end());
          require(out.size() <= max, "filter formula: DNF exceeds ", max, " clauses");
        }
        if (f.children.empty() && !is_or) out = {{}};
        return;
      }
      // AND: distribute (cartesian product of the children's clauses). Empty AND = true.
      out = {{}};
      for (const auto& c : f.children) {
        std::vector<std::vector<Lit>> part, next;
        dnf_rec(c, negate, part, max);
        for (const auto& a : out)
          for (const auto& b : part) {
            auto m = a;
            m.insert(m.end(), b.begin(), b.end());
            next.push_back(std::move(m));
            require(next.size() <= max, "filter formula: DNF exceeds ", max, " clauses");
          }
        out = std::move(next);
      }
      return;
    }
  }
}

}  // namespace

std::vector<Clause> to_dnf(const Formula& f, std::size_t max_clauses) {
  std::vector<std::vector<Lit>> raw;
  dnf_rec(f, false, raw, max_clauses);
  std::vector<Clause> out;
  for (const auto& lits : raw) {
    Clause c;
    for (const auto& l : lits) (l.positive ? c.inner : c.outer).push_back(l.group);
    for (auto* v : {&c.inner, &c.outer}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    std::vector<int> both;
    std::set_intersection(c.inner.begin(), c.inner.end(), c.outer.begin(), c.outer.end(),
                          std::back_inserter(both));
    if (!both.empty()) continue;  // g ∧ ¬g: never true
    bool dup = false;
    for (const auto& o : out) dup = dup || (o.inner == c.inner && o.outer == c.outer);
    if (!dup) out.push_back(std::move(c));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
namespace {

/// Formulas nested deeper than this are refused (a formula is evaluated and normalised
/// recursively; a hostile file of 50 000 nested <not> would overflow the stack).
constexpr int kMaxFormulaDepth = 64;
constexpr std::size_t kMaxRegexLength = 4096;

struct Parser {
  const std::string& text;
  const std::string& src;
  FilterConfig& cfg;
  xml::LineIndex lines{text};

  std::string at(const pugi::xml_node& n) const {
    return src + ": " + lines.where(xml::node_offset(n));
  }
  int line_of(const pugi::xml_node& n) const {
    return static_cast<int>(lines.line(static_cast<std::size_t>(n.offset_debug())));
  }

  int group_index(const std::string& id, const std::string& w) const {
    for (std::size_t i = 0; i < cfg.groups.size(); ++i)
      if (cfg.groups[i].id == id) return static_cast<int>(i);
    std::string list;
    for (const auto& g : cfg.groups) list += (list.empty() ? "" : ", ") + g.id;
    fail(w, ": unknown group id '", id, "'; declared groups: ", list.empty() ? "none" : list);
  }

  Formula formula(const pugi::xml_node& n, int depth = 1) const {
    const std::string w = at(n);
    require(depth <= kMaxFormulaDepth, w, ": formulas nest deeper than ", kMaxFormulaDepth,
            " levels; write them flatter");
    const std::string name = n.name();
    Formula f;
    if (name == "group") {
      xml::check_attributes(n, {"id", "part"}, w);
      const std::string part = xml::required(n, "part", w);
      require(part == "inner" || part == "outer", w, ": part=\"", part,
              "\" must be \"inner\" or \"outer\"");
      Formula g;
      g.kind = Formula::Kind::kGroup;
      g.group = group_index(xml::required(n, "id", w), w);
      if (part == "inner") return g;
      f.kind = Formula::Kind::kNot;
      f.children.push_back(std::move(g));
      return f;
    }
    if (name == "intersection" || name == "union" || name == "not") {
      xml::check_attributes(n, {}, w);
      f.kind = name == "intersection" ? Formula::Kind::kAnd
               : name == "union"      ? Formula::Kind::kOr
                                      : Formula::Kind::kNot;
      for (const auto& c : n.children()) {
        if (c.type() == pugi::node_element)
          f.children.push_back(formula(c, depth + 1));
        else
          require(c.type() == pugi::node_comment || is_blank(c), at(c),
                  ": unexpected text inside <", name, ">");
      }
      require(!f.children.empty(), w, ": <", name, "> is empty");
      require(name != "not" || f.children.size() == 1, w, ": <not> takes exactly one child, got ",
              f.children.size());
      return f;
    }
    fail(w, ": unknown formula element <", name, ">; allowed: group, intersection, union, not");
  }

  static bool is_blank(const pugi::xml_node& c) {
    if (c.type() != pugi::node_pcdata) return false;
    const std::string v = c.value();
    return v.find_first_not_of(" \t\r\n") == std::string::npos;
  }

  void action(const pugi::xml_node& n) {
    const std::string w = at(n);
    const std::string name = n.name();
    Action a;
    a.line = line_of(n);
    if (name == "remove") {
      a.type = ActionType::kRemove;
      xml::check_attributes(n, {}, w);
    } else if (name == "invalidate") {
      a.type = ActionType::kInvalidate;
      xml::check_attributes(n, {}, w);
    } else if (name == "setpos") {
      a.type = ActionType::kSetPos;
      xml::check_attributes(n, {"x", "y", "z"}, w);
      a.x = xml::number(n, "x", w);
      a.y = xml::number(n, "y", w);
      a.z = xml::number(n, "z", w);
    } else if (name == "label") {
      a.type = ActionType::kLabel;
      xml::check_attributes(n, {"value"}, w);
      const double v = xml::number(n, "value", w);
      require(v >= 0 && v <= 4294967295.0 && v == std::floor(v), w,
              ": <label> value must be an integer 0..4294967295");
      a.label = static_cast<std::uint32_t>(v);
    } else if (name == "color") {
      a.type = ActionType::kColor;
      xml::check_attributes(n, {"r", "g", "b"}, w);
      std::uint8_t* dst[3] = {&a.r, &a.g, &a.b};
      const char* keys[3] = {"r", "g", "b"};
      for (int i = 0; i < 3; ++i) {
        const double v = xml::number(n, keys[i], w);
        require(v >= 0 && v <= 255 && v == std::floor(v), w, ": <color> ", keys[i], "=", v,
                " must be an integer 0..255");
        *dst[i] = static_cast<std::uint8_t>(v);
      }
    } else if (name == "intensity") {
      a.type = ActionType::kIntensity;
      xml::check_attributes(n, {"value"}, w);
      a.intensity = static_cast<float>(xml::number(n, "value", w));
    } else if (name == "filterdepthimg") {
      a.type = ActionType::kFilterDepthImage;
      xml::check_attributes(n, {"value"}, w);
      a.depth_value = n.attribute("value") ? static_cast<float>(xml::number(n, "value", w))
                                           : std::numeric_limits<float>::quiet_NaN();
    } else {
      fail(w, ": unknown element <", name,
           ">; allowed: primitivegroup, remove, invalidate, setpos, label, color, intensity, "
           "filterdepthimg");
    }
    a.formula.kind = Formula::Kind::kOr;
    for (const auto& c : n.children()) {
      if (c.type() == pugi::node_element)
        a.formula.children.push_back(formula(c));
      else
        require(c.type() == pugi::node_comment || is_blank(c), at(c), ": unexpected text inside <",
                name, ">");
    }
    require(!a.formula.children.empty(), w, ": <", name,
            "> has no formula (no <group>, <intersection>, <union> or <not> inside)");
    try {
      a.dnf = to_dnf(a.formula);
    } catch (const InvalidArgument& e) {
      fail(w, ": ", e.what());
    }
    cfg.actions.push_back(std::move(a));
  }

  void group(const pugi::xml_node& n) {
    const std::string w = at(n);
    require(cfg.actions.empty(), w, ": <primitivegroup> must come before the actions");
    xml::check_attributes(n, {"id", "regex", "padding"}, w);
    PrimitiveGroup g;
    g.id = xml::required(n, "id", w);
    require(!g.id.empty(), w, ": group id is empty");
    for (const auto& o : cfg.groups)
      require(o.id != g.id, w, ": group id '", g.id, "' is declared twice");
    g.regex = xml::required(n, "regex", w);
    require(g.regex.size() <= kMaxRegexLength, w, ": the regex of group '", g.id, "' is ",
            g.regex.size(), " characters long; at most ", kMaxRegexLength);
    try {
      const robot::DescriptionPattern check(g.regex);
    } catch (const InvalidArgument& e) {
      fail(w, ": group '", g.id, "': ", e.what());
    }
    if (n.attribute("padding")) {
      g.padding_m = xml::number(n, "padding", w);
      require(g.padding_m >= 0, w, ": padding ", g.padding_m, " must be >= 0 (metres)");
    }
    cfg.groups.push_back(std::move(g));
  }
};

}  // namespace

FilterConfig parse_filter_config(const std::string& text, const std::string& src) {
  pugi::xml_document doc;
  const pugi::xml_node root = xml::load(doc, text, src, "pointcloudfilter");
  FilterConfig cfg;
  cfg.source = src;
  Parser p{text, src, cfg};
  xml::check_attributes(root, {}, p.at(root));
  for (const auto& n : root.children()) {
    if (n.type() != pugi::node_element) {
      require(n.type() == pugi::node_comment || Parser::is_blank(n), p.at(n),
              ": unexpected text in <pointcloudfilter>");
      continue;
    }
    if (std::string(n.name()) == "primitivegroup")
      p.group(n);
    else
      p.action(n);
  }
  require(!cfg.actions.empty(), src, ": the configuration has no action");
  return cfg;
}

FilterConfig read_filter_config(const std::filesystem::path& path) {
  const std::string text_ = io::strict::read_text_file(path, "filter configuration");
  return parse_filter_config(text_, path.string());
}

}  // namespace hemline::filter
