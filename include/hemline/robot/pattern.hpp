// Patterns over primitive descriptions (the filter's primitive groups, thesis 4.1.2; the
// workcell's robot.cloth_contact): regular expressions in RE2's syntax, matched in time linear in
// the text whatever the pattern (no backtracking: a pattern such as (a|aa)*c cannot hang, and a
// long description cannot overflow the stack). RE2 has no backreferences or lookaround.
#pragma once

#include <memory>
#include <string>
#include <string_view>

namespace hemline::robot {

class DescriptionPattern {
 public:
  /// @throws InvalidArgument naming the pattern and RE2's reason when it does not compile (a
  ///   syntax error, or a pattern larger than RE2's memory budget).
  explicit DescriptionPattern(const std::string& pattern);
  DescriptionPattern(DescriptionPattern&&) noexcept;
  DescriptionPattern& operator=(DescriptionPattern&&) noexcept;
  ~DescriptionPattern();
  /// The whole text matches (anchored at both ends).
  bool full_match(std::string_view text) const;
  /// Some part of the text matches.
  bool search(std::string_view text) const;
  const std::string& pattern() const { return pattern_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string pattern_;
};

}  // namespace hemline::robot
