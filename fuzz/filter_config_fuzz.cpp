// libFuzzer: parse_filter_config must either return a configuration whose formulas normalise, or
// throw InvalidArgument — never crash, hang or exhaust the stack (nesting, regexes, DNF size).
#include <cstdint>
#include <string>

#include "hemline/core/error.hpp"
#include "hemline/filter/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto cfg = hemline::filter::parse_filter_config(
        std::string(reinterpret_cast<const char*>(data), size), "fuzz.xml");
    for (const auto& a : cfg.actions) (void)hemline::filter::to_dnf(a.formula);
  } catch (const hemline::InvalidArgument&) {
  }
  return 0;
}
