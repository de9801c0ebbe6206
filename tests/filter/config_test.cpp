#include "hemline/filter/config.hpp"

#include "hemline/filter/filter.hpp"

#include <gtest/gtest.h>

#include "filter/listings.hpp"
#include "test_util.hpp"

namespace hemline::filter {

TEST(FilterConfig, ParsesListing41AsThreeSingleLiteralClauses) {
  const FilterConfig c = parse_filter_config(kListing41, "4.1.xml");
  ASSERT_EQ(c.groups.size(), 3u);
  EXPECT_EQ(c.groups[1].regex, "rh_\\w+|ra_\\w+|lh_\\w+|la_\\w+");
  ASSERT_EQ(c.actions.size(), 1u);
  EXPECT_EQ(c.actions[0].type, ActionType::kRemove);
  const auto& d = c.actions[0].dnf;
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0].inner, std::vector<int>{0});
  EXPECT_EQ(d[1].inner, std::vector<int>{1});
  EXPECT_EQ(d[2].outer, std::vector<int>{2});
}

TEST(FilterConfig, ParsesListing42AsOneClauseOfTwoNegations) {
  const FilterConfig c = parse_filter_config(kListing42, "4.2.xml");
  const auto& d = c.actions[0].dnf;
  ASSERT_EQ(d.size(), 1u);
  EXPECT_TRUE(d[0].inner.empty());
  EXPECT_EQ(d[0].outer, (std::vector<int>{0, 1}));
}

TEST(FilterConfig, DnfOfNestedFormulasMatchesDirectEvaluation) {
  // Random formulas over 4 groups, every assignment of memberships: DNF == direct evaluation.
  std::mt19937 rng(11);
  std::function<Formula(int)> gen = [&](int depth) {
    Formula f;
    const int k = depth <= 0 ? 0 : static_cast<int>(rng() % 4);
    if (k == 0) {
      f.kind = Formula::Kind::kGroup;
      f.group = static_cast<int>(rng() % 4);
    } else if (k == 1) {
      f.kind = Formula::Kind::kNot;
      f.children.push_back(gen(depth - 1));
    } else {
      f.kind = k == 2 ? Formula::Kind::kAnd : Formula::Kind::kOr;
      const int n = 1 + static_cast<int>(rng() % 3);
      for (int i = 0; i < n; ++i) f.children.push_back(gen(depth - 1));
    }
    return f;
  };
  for (int trial = 0; trial < 300; ++trial) {
    const Formula f = gen(4);
    const auto dnf = to_dnf(f);
    for (int m = 0; m < 16; ++m) {
      const auto in = [&](int g) { return ((m >> g) & 1) != 0; };
      bool d = false;
      for (const auto& c : dnf) {
        bool ok = true;
        for (int g : c.inner) ok = ok && in(g);
        for (int g : c.outer) ok = ok && !in(g);
        d = d || ok;
      }
      ASSERT_EQ(d, f.eval(in)) << "trial " << trial << " assignment " << m;
    }
  }
}

TEST(FilterConfig, AllActionsAndNestingParse) {
  const FilterConfig c = parse_filter_config(R"(<pointcloudfilter>
  <primitivegroup id="A" regex="a.*" padding="0.02"/>
  <primitivegroup id="B" regex="b.*"/>
  <label value="7"><not><union><group id="A" part="inner"/><group id="B" part="inner"/></union></not></label>
  <color r="255" g="0" b="10"><group id="A" part="inner"/></color>
  <intensity value="0.5"><group id="B" part="inner"/></intensity>
  <setpos x="0" y="0" z="-10"><group id="B" part="outer"/></setpos>
  <filterdepthimg><group id="A" part="inner"/></filterdepthimg>
  <invalidate><group id="A" part="inner"/></invalidate>
  <remove><group id="B" part="inner"/></remove>
</pointcloudfilter>)",
                                             "all.xml");
  ASSERT_EQ(c.actions.size(), 7u);
  EXPECT_DOUBLE_EQ(c.groups[0].padding_m, 0.02);
  EXPECT_EQ(c.actions[0].label, 7u);
  EXPECT_EQ(c.actions[0].dnf.size(), 1u);  // ¬(A ∨ B) = ¬A ∧ ¬B
  EXPECT_EQ(c.actions[1].r, 255);
  EXPECT_TRUE(std::isnan(c.actions[4].depth_value));
  EXPECT_EQ(c.actions[6].line, 10);
}

TEST(FilterConfig, BadConfigurationsNameLineAndColumn) {
  EXPECT_INVALID(
      parse_filter_config("<pointcloudfilter>\n  <remove>\n</pointcloudfilter>", "m.xml"),
      "m.xml: line 3, column 3: malformed XML");
  EXPECT_INVALID(parse_filter_config("<pointcloudfilter>\n <primitivegroup id=\"A\" regex=\"a\" "
                                     "color=\"x\"/>\n</pointcloudfilter>",
                                     "m.xml"),
                 "m.xml: line 2, column 2: <primitivegroup> has unknown attribute 'color'; "
                 "allowed: id, regex, padding");
  EXPECT_INVALID(
      parse_filter_config("<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><erase><group "
                          "id=\"A\" part=\"inner\"/></erase></pointcloudfilter>",
                          "m"),
      "unknown element <erase>; allowed: primitivegroup, remove");
  EXPECT_INVALID(
      parse_filter_config("<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove><group "
                          "id=\"B\" part=\"inner\"/></remove></pointcloudfilter>",
                          "m"),
      "unknown group id 'B'; declared groups: A");
  EXPECT_INVALID(
      parse_filter_config("<pointcloudfilter><primitivegroup id=\"A\" regex=\"a(\"/><remove><group "
                          "id=\"A\" part=\"inner\"/></remove></pointcloudfilter>",
                          "m"),
      "group 'A': regex \"a(\" is invalid: missing )");
  EXPECT_INVALID(
      parse_filter_config("<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove><group "
                          "id=\"A\" part=\"middle\"/></remove></pointcloudfilter>",
                          "m"),
      "part=\"middle\" must be \"inner\" or \"outer\"");
  EXPECT_INVALID(
      parse_filter_config(
          "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove/></pointcloudfilter>",
          "m"),
      "<remove> has no formula");
  EXPECT_INVALID(parse_filter_config(
                     "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><color r=\"256\" "
                     "g=\"0\" b=\"0\"><group id=\"A\" part=\"inner\"/></color></pointcloudfilter>",
                     "m"),
                 "r=256 must be an integer 0..255");
  EXPECT_INVALID(
      parse_filter_config(
          "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\" padding=\"nan\"/><remove><group "
          "id=\"A\" part=\"inner\"/></remove></pointcloudfilter>",
          "m"),
      "is not a finite number");
  EXPECT_INVALID(
      parse_filter_config(
          "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><primitivegroup id=\"A\" "
          "regex=\"b\"/><remove><group id=\"A\" part=\"inner\"/></remove></pointcloudfilter>",
          "m"),
      "declared twice");
  EXPECT_INVALID(
      parse_filter_config(
          "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove><not><group id=\"A\" "
          "part=\"inner\"/><group id=\"A\" part=\"inner\"/></not></remove></pointcloudfilter>",
          "m"),
      "<not> takes exactly one child");
  EXPECT_INVALID(parse_filter_config("<filter/>", "m"), "root element must be <pointcloudfilter>");
}

TEST(FilterConfig, HostileConfigurationsAreBoundedWork) {
  // 50 000 nested <not> once overflowed the stack: refused by name at depth 65.
  std::string deep = "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove>";
  for (int i = 0; i < 50000; ++i) deep += "<not>";
  deep += "<group id=\"A\" part=\"inner\"/>";
  for (int i = 0; i < 50000; ++i) deep += "</not>";
  deep += "</remove></pointcloudfilter>";
  EXPECT_INVALID(parse_filter_config(deep, "deep"), "formulas nest deeper than 64 levels");
  // A wide formula (100 000 children) is parsed in linear time (locations by binary search).
  std::string wide = "<pointcloudfilter><primitivegroup id=\"A\" regex=\"a\"/><remove>\n";
  for (int i = 0; i < 100000; ++i) wide += "<group id=\"A\" part=\"inner\"/>\n";
  wide += "<group id=\"B\" part=\"inner\"/></remove></pointcloudfilter>";
  EXPECT_INVALID(parse_filter_config(wide, "wide"),
                 "wide: line 100002, column 1: unknown group id 'B'");
  // Regexes are matched in linear time: backtracking patterns cannot hang, long texts cannot
  // overflow the stack.
  const FilterConfig cfg = parse_filter_config(
      "<pointcloudfilter><primitivegroup id=\"A\" regex=\"(a|aa)*c\"/>"
      "<primitivegroup id=\"B\" regex=\".*\"/><remove><group id=\"B\" part=\"inner\"/></remove>"
      "</pointcloudfilter>",
      "m");
  const std::vector<robot::Primitive> prims = {
      robot::make_sphere(std::string(60, 'a'), {0, 0, 0}, 1),
      robot::make_sphere(std::string(50000, 'x'), {5, 0, 0}, 1)};
  const GroupAssignment g = assign_groups(cfg, prims);
  EXPECT_EQ(g.group_of[0], 1);  // ".*" matches; "(a|aa)*c" does not (no c), quickly
  EXPECT_EQ(g.group_of[1], 1);
  EXPECT_INVALID(parse_filter_config("<pointcloudfilter><primitivegroup id=\"A\" regex=\"" +
                                         std::string(5000, 'a') +
                                         "\"/><remove><group id=\"A\" "
                                         "part=\"inner\"/></remove></pointcloudfilter>",
                                     "m"),
                 "characters long; at most 4096");
}

}  // namespace hemline::filter
