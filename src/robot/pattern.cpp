#include "hemline/robot/pattern.hpp"

#include <re2/re2.h>

#include "hemline/core/error.hpp"

namespace hemline::robot {

struct DescriptionPattern::Impl {
  explicit Impl(const std::string& p) : re(p, RE2::Quiet) {}
  RE2 re;
};

DescriptionPattern::DescriptionPattern(const std::string& pattern)
    : impl_(std::make_unique<Impl>(pattern)), pattern_(pattern) {
  require(impl_->re.ok(), "regex \"", pattern.size() > 200 ? pattern.substr(0, 200) + "…" : pattern,
          "\" is invalid: ", impl_->re.error());
}

DescriptionPattern::DescriptionPattern(DescriptionPattern&&) noexcept = default;
DescriptionPattern& DescriptionPattern::operator=(DescriptionPattern&&) noexcept = default;
DescriptionPattern::~DescriptionPattern() = default;

bool DescriptionPattern::full_match(std::string_view text) const {
  return RE2::FullMatch(re2::StringPiece(text.data(), text.size()), impl_->re);
}

bool DescriptionPattern::search(std::string_view text) const {
  return RE2::PartialMatch(re2::StringPiece(text.data(), text.size()), impl_->re);
}

}  // namespace hemline::robot
