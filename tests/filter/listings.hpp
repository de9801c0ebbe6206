// The thesis's filter configurations, verbatim (without the listings' line numbers), shared by
// the C++ and Python filter tests: tests/data/thesis_listing_4_{1,2}.xml.
#pragma once

#include <fstream>
#include <sstream>
#include <string>

namespace hemline::filter {

/// The text of tests/data/<name>.
inline std::string test_data_text(const std::string& name) {
  std::ifstream in(std::string(HEMLINE_SOURCE_DIR) + "/tests/data/" + name, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Thesis Listing 4.1 (Example 1) and Listing 4.2 (Example 2).
inline const std::string kListing41 = test_data_text("thesis_listing_4_1.xml");
inline const std::string kListing42 = test_data_text("thesis_listing_4_2.xml");

}  // namespace hemline::filter
