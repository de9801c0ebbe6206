// libFuzzer: the JSON readers (camera, scene, script — selected by the first byte) must either
// return a valid value or throw InvalidArgument, naming the source.
#include <cstdint>
#include <string>

#include "hemline/core/error.hpp"
#include "hemline/io/camera_json.hpp"
#include "hemline/sim/scene.hpp"
#include "hemline/sim/script.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0:
        (void)hemline::io::parse_camera_json(text, "fuzz.json");
        break;
      case 1:
        // Relative mesh paths resolve against a directory that does not exist.
        hemline::sim::parse_scene(text, "fuzz.json", "/nonexistent-hemline-fuzz").validate();
        break;
      default:
        (void)hemline::sim::parse_script(text, "fuzz.json");
    }
  } catch (const hemline::InvalidArgument&) {
  }
  return 0;
}
