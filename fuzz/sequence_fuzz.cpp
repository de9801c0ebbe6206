// libFuzzer: a recorded sequence's index (sequence.json) must be read or refused with
// InvalidArgument; frames it names that are missing or malformed are errors too.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hemline/core/error.hpp"
#include "hemline/io/sequence.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() /
             ("hemline-sequence-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  {
    std::ofstream(dir / "sequence.json", std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const hemline::io::SequenceReader seq(dir);
    for (std::size_t k = 0; k < seq.size() && k < 4; ++k) (void)seq.frame(k);
  } catch (const hemline::InvalidArgument&) {
  }
  return 0;
}
