// PCD (Point Cloud Data, PCL's format) reading and writing: VERSION 0.7 (0.6/0.5 headers accepted),
// DATA ascii, binary and binary_compressed (LZF, field-by-field layout).
//
// Fields read into OrganizedCloud: x y z (required; F 4 or F 8), rgb (F 4 packed 0x00RRGGBB) or
// rgba (U 4, 0xAARRGGBB; alpha is not kept), normal_x normal_y normal_z (F 4/8), label (U or I,
// 1/2/4 bytes, non-negative) and intensity (any numeric type). Other fields (curvature, "_"
// padding, descriptors) are skipped and listed in PcdFile::ignored_fields. Written files use x y z
// [rgb] [normal_x normal_y normal_z] [label] [intensity] with F 4 / U 4 types.
//
// Malformed input throws hemline::InvalidArgument naming the source, the header line or data
// byte offset, and what was expected; a cloud is never returned half-read.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "hemline/core/cloud.hpp"

namespace hemline::io {

enum class PcdEncoding { kAscii, kBinary, kBinaryCompressed };

/// "ascii", "binary" or "binary_compressed". @throws InvalidArgument for anything else.
PcdEncoding parse_pcd_encoding(std::string_view name);
std::string_view to_string(PcdEncoding e);

struct PcdField {
  std::string name;
  int size = 4;     ///< bytes per element: 1, 2, 4 or 8
  char type = 'F';  ///< 'F' float, 'U' unsigned, 'I' signed
  int count = 1;    ///< elements per point
};

struct PcdHeader {
  std::string version;
  std::vector<PcdField> fields;
  int width = 0;
  int height = 0;
  std::array<double, 7> viewpoint{0, 0, 0, 1, 0, 0, 0};  ///< tx ty tz qw qx qy qz
  std::size_t points = 0;
  PcdEncoding encoding = PcdEncoding::kBinary;
  std::size_t data_offset = 0;  ///< byte offset of the data section
};

struct PcdFile {
  OrganizedCloud cloud;
  PcdHeader header;
  std::vector<std::string> ignored_fields;
};

/// Parses PCD bytes; `source` names them in error messages (a file name).
PcdFile parse_pcd(std::span<const std::uint8_t> bytes, const std::string& source);
/// Reads a PCD file with its header. @throws InvalidArgument if unreadable or malformed.
PcdFile read_pcd_file(const std::filesystem::path& path);
/// Reads a PCD file's cloud.
OrganizedCloud read_pcd(const std::filesystem::path& path);

/// The identity VIEWPOINT (tx ty tz qw qx qy qz).
inline constexpr std::array<double, 7> kIdentityViewpoint{0, 0, 0, 1, 0, 0, 0};
/// Encodes a cloud (its width/height kept) as PCD bytes with the given VIEWPOINT.
/// @throws InvalidArgument if inconsistent or a viewpoint value is not finite.
std::vector<std::uint8_t> encode_pcd(const OrganizedCloud& cloud, PcdEncoding encoding,
                                     const std::array<double, 7>& viewpoint = kIdentityViewpoint);
/// Writes a PCD file (atomically: io::write_file_atomic).
void write_pcd(const std::filesystem::path& path, const OrganizedCloud& cloud,
               PcdEncoding encoding = PcdEncoding::kBinaryCompressed,
               const std::array<double, 7>& viewpoint = kIdentityViewpoint);

}  // namespace hemline::io
