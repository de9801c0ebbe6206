// XML configuration of the semantic point-cloud filter (thesis 4.1.2, Listings 4.1 and 4.2).
//
//   <pointcloudfilter>
//     <primitivegroup id="Robot" regex="rh_\w+|ra_\w+|lh_\w+|la_\w+" padding="0.01"/>
//     <primitivegroup id="Workspace" regex="workspace"/>
//     <remove>                       <!-- an action; its children form a union (DNF in the thesis)
//     -->
//       <group id="Robot" part="inner"/>
//       <group id="Workspace" part="outer"/>
//       <intersection> ... </intersection>
//     </remove>
//   </pointcloudfilter>
//
// Groups: `regex` (RE2 syntax, robot::DescriptionPattern: linear time, at most 4096 characters)
// must match a primitive's *whole* description (anchored at both ends: "rh_\w+" matches
// "rh_palm" but not "xrh_palm"); `padding` (metres,
// >= 0, default 0) grows every primitive of the group. Groups must be disjoint, their number is
// unlimited.
// Formulas: <group id part="inner|outer"/> (inside / outside the group), <intersection>, <union>,
// <not> (one child), nested up to 64 levels; normalised to disjunctive normal form internally
// (at most 4096 clauses).
// Actions, applied in document order, membership computed once from the input cloud:
//   <remove>              drop the points (the cloud becomes unorganized; done last)
//   <invalidate>          set x y z to NaN (the cloud stays organized)
//   <setpos x= y= z=>     move the points to a position
//   <label value=>        set the label channel (uint32; enabled if absent)
//   <color r= g= b=>      set rgb (integers 0..255; enabled if absent)
//   <intensity value=>    set the intensity channel
//   <filterdepthimg value=>  write value (metres, default NaN = invalid) into the source depth
//                         image at the points' pixels; works together with <remove>
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace hemline::filter {

/// A formula over group memberships. kGroup: inside group `group` (its index in
/// FilterConfig::groups); kNot, kAnd, kOr with children.
struct Formula {
  enum class Kind { kGroup, kNot, kAnd, kOr };
  Kind kind = Kind::kOr;
  int group = -1;
  std::vector<Formula> children;

  /// Direct recursive evaluation; `inside(g)` tells whether the point is inside group g.
  template <class Inside>
  bool eval(const Inside& inside) const {
    switch (kind) {
      case Kind::kGroup:
        return inside(group);
      case Kind::kNot:
        return !children[0].eval(inside);
      case Kind::kAnd:
        for (const auto& c : children)
          if (!c.eval(inside)) return false;
        return true;
      case Kind::kOr:
        for (const auto& c : children)
          if (c.eval(inside)) return true;
        return false;
    }
    return false;
  }
};

/// One conjunctive clause of a DNF: all groups in `inner` and none in `outer`.
struct Clause {
  std::vector<int> inner;
  std::vector<int> outer;
};

/// Normalises a formula to disjunctive normal form (contradictory clauses dropped, duplicates
/// merged). @throws InvalidArgument if the DNF would exceed `max_clauses`.
std::vector<Clause> to_dnf(const Formula& f, std::size_t max_clauses = 4096);

struct PrimitiveGroup {
  std::string id;
  std::string regex;
  double padding_m = 0.0;
};

enum class ActionType {
  kRemove,
  kInvalidate,
  kSetPos,
  kLabel,
  kColor,
  kIntensity,
  kFilterDepthImage
};
const char* to_string(ActionType t);

struct Action {
  ActionType type = ActionType::kRemove;
  Formula formula;             ///< which points
  std::vector<Clause> dnf;     ///< the same, normalised
  double x = 0, y = 0, z = 0;  ///< setpos
  std::uint32_t label = 0;
  std::uint8_t r = 0, g = 0, b = 0;
  float intensity = 0;
  float depth_value = 0;  ///< filterdepthimg (NaN by default)
  int line = 0;           ///< where in the configuration file
};

struct FilterConfig {
  std::vector<PrimitiveGroup> groups;
  std::vector<Action> actions;
  std::string source;  ///< file name for messages
};

/// Parses the XML text. @throws InvalidArgument naming source, line and column: malformed XML,
/// unknown elements or attributes (listing the allowed ones), unknown or duplicate group ids,
/// invalid regexes, bad values, empty actions.
FilterConfig parse_filter_config(const std::string& xml_text, const std::string& source);
FilterConfig read_filter_config(const std::filesystem::path& path);

}  // namespace hemline::filter
