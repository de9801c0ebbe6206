#include "hemline/io/pcd.hpp"

#include <liblzf/lzf.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "file.hpp"
#include "hemline/core/error.hpp"

namespace hemline::io {

PcdEncoding parse_pcd_encoding(std::string_view name) {
  if (name == "ascii") return PcdEncoding::kAscii;
  if (name == "binary") return PcdEncoding::kBinary;
  if (name == "binary_compressed") return PcdEncoding::kBinaryCompressed;
  fail("PCD encoding '", name, "' is unknown; allowed: ascii, binary, binary_compressed");
}

std::string_view to_string(PcdEncoding e) {
  switch (e) {
    case PcdEncoding::kAscii:
      return "ascii";
    case PcdEncoding::kBinary:
      return "binary";
    case PcdEncoding::kBinaryCompressed:
      return "binary_compressed";
  }
  return "?";
}

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

enum class Target { kX, kY, kZ, kRgb, kNx, kNy, kNz, kLabel, kIntensity, kIgnore };

struct Column {
  Target target = Target::kIgnore;
  PcdField field;
  std::size_t offset = 0;  // byte offset within one point (AoS layout)
};

template <class T>
std::optional<T> parse_number(std::string_view s) {
  T v{};
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if constexpr (std::is_floating_point_v<T>) {
    if (!s.empty() && s.front() == '+') ++b;
  }
  auto r = std::from_chars(b, e, v);
  if (r.ec != std::errc() || r.ptr != e) return std::nullopt;
  return v;
}

struct HeaderParse {
  PcdHeader header;
  std::size_t lines = 0;  // lines consumed by the header
};

HeaderParse parse_header(std::span<const std::uint8_t> bytes, const std::string& src) {
  HeaderParse hp;
  PcdHeader& h = hp.header;
  std::vector<std::string> names;
  std::vector<int> sizes, counts;
  std::vector<char> types;
  bool have_width = false, have_height = false, have_points = false, have_data = false;
  std::size_t pos = 0, line_no = 0;
  const auto* text = reinterpret_cast<const char*>(bytes.data());
  while (pos < bytes.size() && !have_data) {
    std::size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    ++line_no;
    std::string_view line(text + pos, end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto tok = detail::split_blanks(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    const auto where = [&] { return hemline::to_message(src, ": header line ", line_no); };
    auto need_args = [&](std::size_t n) {
      require(tok.size() == n + 1, where(), ": '", key, "' takes ", n, " value(s), got ",
              tok.size() - 1);
    };
    auto parse_int = [&](std::string_view s, const char* what) {
      auto v = parse_number<long long>(s);
      require(v.has_value() && *v >= 0 && *v <= std::numeric_limits<int>::max(), where(), ": ",
              what, " '", s, "' is not a non-negative integer");
      return static_cast<int>(*v);
    };
    if (key == "VERSION") {
      need_args(1);
      h.version = std::string(tok[1]);
    } else if (key == "FIELDS" || key == "COLUMNS") {
      require(tok.size() >= 2, where(), ": FIELDS lists no field");
      for (std::size_t i = 1; i < tok.size(); ++i) names.emplace_back(tok[i]);
    } else if (key == "SIZE") {
      for (std::size_t i = 1; i < tok.size(); ++i) {
        const int s = parse_int(tok[i], "SIZE");
        require(s == 1 || s == 2 || s == 4 || s == 8, where(), ": SIZE ", s,
                " is not one of 1, 2, 4, 8");
        sizes.push_back(s);
      }
    } else if (key == "TYPE") {
      for (std::size_t i = 1; i < tok.size(); ++i) {
        require(tok[i].size() == 1 && (tok[i][0] == 'F' || tok[i][0] == 'U' || tok[i][0] == 'I'),
                where(), ": TYPE '", tok[i], "' is not one of F, U, I");
        types.push_back(tok[i][0]);
      }
    } else if (key == "COUNT") {
      for (std::size_t i = 1; i < tok.size(); ++i) {
        const int c = parse_int(tok[i], "COUNT");
        require(c >= 1, where(), ": COUNT must be >= 1");
        counts.push_back(c);
      }
    } else if (key == "WIDTH") {
      need_args(1);
      h.width = parse_int(tok[1], "WIDTH");
      have_width = true;
    } else if (key == "HEIGHT") {
      need_args(1);
      h.height = parse_int(tok[1], "HEIGHT");
      have_height = true;
    } else if (key == "VIEWPOINT") {
      need_args(7);
      for (int i = 0; i < 7; ++i) {
        auto v = parse_number<double>(tok[static_cast<std::size_t>(i) + 1]);
        require(v.has_value() && std::isfinite(*v), where(), ": VIEWPOINT value '",
                tok[static_cast<std::size_t>(i) + 1], "' is not a finite number");
        h.viewpoint[static_cast<std::size_t>(i)] = *v;
      }
    } else if (key == "POINTS") {
      need_args(1);
      auto v = parse_number<unsigned long long>(tok[1]);
      require(v.has_value(), where(), ": POINTS '", tok[1], "' is not a non-negative integer");
      h.points = static_cast<std::size_t>(*v);
      have_points = true;
    } else if (key == "DATA") {
      need_args(1);
      if (tok[1] == "ascii")
        h.encoding = PcdEncoding::kAscii;
      else if (tok[1] == "binary")
        h.encoding = PcdEncoding::kBinary;
      else if (tok[1] == "binary_compressed")
        h.encoding = PcdEncoding::kBinaryCompressed;
      else
        fail(where(), ": DATA '", tok[1],
             "' is unknown; expected ascii, binary or binary_compressed");
      have_data = true;
      h.data_offset = pos;
    } else {
      fail(where(), ": unknown header key '", key,
           "'; allowed: VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT VIEWPOINT POINTS DATA");
    }
  }
  hp.lines = line_no;
  require(have_data, src, ": no DATA line in the header (truncated or not a PCD file)");
  require(!names.empty(), src, ": header has no FIELDS line");
  require(sizes.size() == names.size(), src, ": SIZE has ", sizes.size(), " entries for ",
          names.size(), " FIELDS");
  require(types.size() == names.size(), src, ": TYPE has ", types.size(), " entries for ",
          names.size(), " FIELDS");
  if (counts.empty()) counts.assign(names.size(), 1);
  require(counts.size() == names.size(), src, ": COUNT has ", counts.size(), " entries for ",
          names.size(), " FIELDS");
  require(have_width, src, ": header has no WIDTH line");
  if (!have_height) h.height = 1;
  const std::size_t wh = static_cast<std::size_t>(h.width) * static_cast<std::size_t>(h.height);
  if (!have_points) h.points = wh;
  require(h.points == wh, src, ": POINTS ", h.points, " differs from WIDTH x HEIGHT = ", h.width,
          " x ", h.height, " = ", wh);
  for (std::size_t i = 0; i < names.size(); ++i) {
    require(!(types[i] == 'F' && sizes[i] != 4 && sizes[i] != 8), src, ": field '", names[i],
            "' has TYPE F with SIZE ", sizes[i], "; floats must be 4 or 8 bytes");
    h.fields.push_back(PcdField{names[i], sizes[i], types[i], counts[i]});
  }
  return hp;
}

Target target_of(const std::string& name) {
  if (name == "x") return Target::kX;
  if (name == "y") return Target::kY;
  if (name == "z") return Target::kZ;
  if (name == "rgb" || name == "rgba") return Target::kRgb;
  if (name == "normal_x") return Target::kNx;
  if (name == "normal_y") return Target::kNy;
  if (name == "normal_z") return Target::kNz;
  if (name == "label") return Target::kLabel;
  if (name == "intensity") return Target::kIntensity;
  return Target::kIgnore;
}

// Calls fn(i, value) for n values of the PCD type (type, size) at p, p + stride, ...
template <class Fn>
void for_each_value(char type, int size, const std::uint8_t* p, std::size_t stride, std::size_t n,
                    Fn&& fn) {
  auto loop = [&]<class T>(T) {
    for (std::size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, p + i * stride, sizeof(T));
      fn(i, v);
    }
  };
  if (type == 'F') {
    if (size == 4)
      loop(float{});
    else
      loop(double{});
  } else if (type == 'U') {
    switch (size) {
      case 1:
        loop(std::uint8_t{});
        break;
      case 2:
        loop(std::uint16_t{});
        break;
      case 4:
        loop(std::uint32_t{});
        break;
      default:
        loop(std::uint64_t{});
        break;
    }
  } else {
    switch (size) {
      case 1:
        loop(std::int8_t{});
        break;
      case 2:
        loop(std::int16_t{});
        break;
      case 4:
        loop(std::int32_t{});
        break;
      default:
        loop(std::int64_t{});
        break;
    }
  }
}

// Fills the cloud's channel for one column from binary data (stride bytes between points).
void decode_column(const Column& c, const std::uint8_t* p, std::size_t stride,
                   OrganizedCloud& cloud, const std::string& src) {
  const std::size_t n = cloud.size();
  if (n == 0) return;  // an empty cloud (e.g. WIDTH 0): no channel memory to point into
  const PcdField& f = c.field;
  switch (c.target) {
    case Target::kX:
    case Target::kY:
    case Target::kZ:
    case Target::kNx:
    case Target::kNy:
    case Target::kNz: {
      const bool is_normal =
          c.target == Target::kNx || c.target == Target::kNy || c.target == Target::kNz;
      const int comp =
          static_cast<int>(c.target) - static_cast<int>(is_normal ? Target::kNx : Target::kX);
      float* base = (is_normal ? cloud.normal().data() : cloud.xyz().data())->data() + comp;
      if (f.type == 'F' && f.size == 4) {
        for (std::size_t i = 0; i < n; ++i) std::memcpy(base + 3 * i, p + i * stride, 4);
      } else {
        for_each_value(f.type, f.size, p, stride, n,
                       [&](std::size_t i, auto v) { base[3 * i] = static_cast<float>(v); });
      }
      break;
    }
    case Target::kRgb: {
      require(f.size == 4 && f.type != 'I', src, ": colour field '", f.name,
              "' must be 4 bytes of TYPE F or U (packed 0xAARRGGBB), got ", f.size, " ", f.type);
      Rgb8* out = cloud.rgb().data();
      for (std::size_t i = 0; i < n; ++i) {
        std::uint32_t v;
        std::memcpy(&v, p + i * stride, 4);
        out[i] =
            Rgb8{static_cast<std::uint8_t>((v >> 16) & 0xFF),
                 static_cast<std::uint8_t>((v >> 8) & 0xFF), static_cast<std::uint8_t>(v & 0xFF)};
      }
      break;
    }
    case Target::kLabel: {
      require(f.type != 'F', src, ": field 'label' must be an integer type, got F");
      std::uint32_t* out = cloud.label().data();
      for_each_value(f.type, f.size, p, stride, n, [&](std::size_t i, auto v) {
        using T = decltype(v);
        if constexpr (std::is_signed_v<T>) {
          require(v >= 0, src, ": label of point ", i, " is negative (", static_cast<long long>(v),
                  ")");
        }
        if constexpr (sizeof(T) > 4) {
          require(static_cast<std::uint64_t>(v) <= 0xFFFFFFFFULL, src, ": label of point ", i,
                  " exceeds 32 bits");
        }
        out[i] = static_cast<std::uint32_t>(v);
      });
      break;
    }
    case Target::kIntensity: {
      float* out = cloud.intensity().data();
      for_each_value(f.type, f.size, p, stride, n,
                     [&](std::size_t i, auto v) { out[i] = static_cast<float>(v); });
      break;
    }
    case Target::kIgnore:
      break;
  }
}

// The length LZF data decompresses to (liblzf's format: a control byte c < 32 starts c + 1
// literals; else a back reference of length (c >> 5) + 2, plus the next byte when c >> 5 is 7,
// to an offset of ((c & 31) << 8 | next) + 1 bytes back). −1: a run or reference past the end of
// the data; −2: a reference before the start of the output.
std::int64_t lzf_decoded_size(const std::uint8_t* in, std::size_t n) {
  std::size_t i = 0;
  std::int64_t out = 0;
  while (i < n) {
    const unsigned c = in[i++];
    if (c < 32) {
      if (i + c + 1 > n) return -1;
      i += c + 1;
      out += c + 1;
      continue;
    }
    std::int64_t len = c >> 5;
    if (len == 7) {
      if (i >= n) return -1;
      len += in[i++];
    }
    if (i >= n) return -1;
    const std::int64_t back = ((static_cast<std::int64_t>(c & 31) << 8) | in[i++]) + 1;
    if (back > out) return -2;
    out += len + 2;
  }
  return out;
}

std::string fmt_offset(const std::string& src, std::size_t off) {
  return hemline::to_message(src, ": byte offset ", off);
}

}  // namespace

PcdFile parse_pcd(std::span<const std::uint8_t> bytes, const std::string& src) {
  PcdFile out;
  HeaderParse hp = parse_header(bytes, src);
  PcdHeader& h = hp.header;
  out.header = h;

  // Columns and their targets.
  std::vector<Column> cols;
  std::size_t point_step = 0, total_count = 0;
  bool seen[9] = {};
  for (const auto& f : h.fields) {
    Column c{target_of(f.name), f, point_step};
    if (c.target != Target::kIgnore) {
      auto& s = seen[static_cast<int>(c.target)];
      require(!s, src, ": field '", f.name, "' appears twice (or both rgb and rgba are present)");
      s = true;
      require(f.count == 1, src, ": field '", f.name, "' has COUNT ", f.count, "; expected 1");
    } else {
      out.ignored_fields.push_back(f.name);
    }
    point_step += static_cast<std::size_t>(f.size) * static_cast<std::size_t>(f.count);
    total_count += static_cast<std::size_t>(f.count);
    cols.push_back(c);
  }
  require(
      seen[0] && seen[1] && seen[2], src, ": fields x, y and z are required (FIELDS has ",
      [&] {
        std::string s;
        for (const auto& f : h.fields) s += (s.empty() ? "" : " ") + f.name;
        return s;
      }(),
      ")");

  const std::size_t n = h.points;
  const std::size_t remaining = bytes.size() - h.data_offset;
  // Guard the allocation against headers that claim more points than the data can hold.
  if (h.encoding == PcdEncoding::kBinary) {
    require(point_step == 0 || n <= remaining / point_step, fmt_offset(src, h.data_offset),
            ": binary data for ", n, " points of ", point_step, " bytes needs ", n * point_step,
            " bytes, the file has ", remaining, " (truncated?)");
  } else if (h.encoding == PcdEncoding::kAscii) {
    require(n <= remaining / 2 + 1, fmt_offset(src, h.data_offset), ": ascii data too short for ",
            n, " points (", remaining, " bytes; truncated?)");
    // Every value takes at least one character and a separator: a point of total_count values
    // cannot be longer than the data (this also bounds the per-point record allocated below).
    require(n == 0 || total_count <= remaining / 2 + 1, fmt_offset(src, h.data_offset),
            ": ascii points of ", total_count, " values (sum of COUNT) cannot fit in the ",
            remaining, " bytes of data (truncated?)");
  }
  std::uint32_t csize = 0, usize = 0;
  if (h.encoding == PcdEncoding::kBinaryCompressed) {
    require(remaining >= 8, fmt_offset(src, h.data_offset),
            ": binary_compressed data needs an 8-byte size header, the file has ", remaining,
            " bytes");
    std::memcpy(&csize, bytes.data() + h.data_offset, 4);
    std::memcpy(&usize, bytes.data() + h.data_offset + 4, 4);
    require(n <= std::numeric_limits<std::size_t>::max() / point_step && usize == n * point_step,
            fmt_offset(src, h.data_offset + 4), ": uncompressed size ", usize, " differs from ", n,
            " points x ", point_step, " bytes");
    require(csize <= remaining - 8, fmt_offset(src, h.data_offset), ": compressed size ", csize,
            " exceeds the ", remaining - 8, " bytes left in the file (truncated?)");
    // LZF expands at most ~88x (264 bytes per 3-byte back reference).
    require(usize <= 100ULL * csize + 64, fmt_offset(src, h.data_offset), ": uncompressed size ",
            usize, " is impossible for ", csize, " bytes of LZF data");
    // The stream's own length, by a pass over its control bytes that writes nothing: a header
    // that claims more than the data holds is refused before anything is allocated.
    const std::int64_t real = lzf_decoded_size(bytes.data() + h.data_offset + 8, csize);
    require(real >= 0, fmt_offset(src, h.data_offset + 8), ": LZF data is corrupt (",
            real == -1 ? "a run past the end of the data" : "a back reference before the start",
            ")");
    require(static_cast<std::uint64_t>(real) == usize, fmt_offset(src, h.data_offset + 8),
            ": LZF data decompresses to ", real, " bytes, the header says ", usize);
  }

  OrganizedCloud& cloud = out.cloud;
  cloud = OrganizedCloud(h.width, h.height);
  if (seen[static_cast<int>(Target::kRgb)]) cloud.enable_rgb();
  if (seen[static_cast<int>(Target::kNx)] || seen[static_cast<int>(Target::kNy)] ||
      seen[static_cast<int>(Target::kNz)])
    cloud.enable_normal();
  if (seen[static_cast<int>(Target::kLabel)]) cloud.enable_label();
  if (seen[static_cast<int>(Target::kIntensity)]) cloud.enable_intensity();

  const std::uint8_t* data = bytes.data() + h.data_offset;
  if (h.encoding == PcdEncoding::kBinary) {
    require(remaining == n * point_step, fmt_offset(src, h.data_offset), ": binary data is ",
            remaining, " bytes; ", n, " points of ", point_step, " bytes need exactly ",
            n * point_step);
    for (const auto& c : cols) decode_column(c, data + c.offset, point_step, cloud, src);
  } else if (h.encoding == PcdEncoding::kBinaryCompressed) {
    // Per-thread scratch for the decompressed field blocks: reused across reads, so that reading a
    // stream of frames does not fault in fresh pages for it every time.
    thread_local std::vector<std::uint8_t> soa;
    if (soa.size() < usize) soa.resize(usize);
    if (usize > 0) {
      require(csize > 0, fmt_offset(src, h.data_offset), ": compressed size is 0 for ", usize,
              " bytes of data");
      const unsigned got = lzf_decompress(data + 8, csize, soa.data(), usize);
      require(got == usize, fmt_offset(src, h.data_offset + 8),
              ": LZF data is corrupt (decompressed ", got, " of ", usize, " bytes)");
    }
    std::size_t block = 0;
    for (const auto& c : cols) {
      const std::size_t step = static_cast<std::size_t>(c.field.size) * c.field.count;
      decode_column(c, soa.data() + block, step, cloud, src);
      block += step * n;
    }
  } else {  // ascii: one point per line
    const auto* text = reinterpret_cast<const char*>(data);
    // A file cut in the middle of its last line would read a shorter last number (12582912 →
    // 12): PCD writers end every line, so an unterminated last line is refused.
    {
      std::size_t last = remaining;
      while (last > 0 && (text[last - 1] == ' ' || text[last - 1] == '\t')) --last;
      require(last == 0 || text[last - 1] == '\n', src,
              ": the last line of the ascii data has no end (file cut short?)");
    }
    std::size_t pos = 0, line_no = hp.lines, i = 0;
    std::vector<std::uint8_t> point(n == 0 ? 0 : point_step);
    std::vector<std::string_view> tok;
    while (pos < remaining) {
      std::size_t end = pos;
      while (end < remaining && text[end] != '\n') ++end;
      ++line_no;
      std::string_view line(text + pos, end - pos);
      pos = end < remaining ? end + 1 : end;
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      tok = detail::split_blanks(line);
      if (tok.empty()) continue;
      require(i < n, src, ": line ", line_no, ": more than the ", n, " points of the header");
      require(tok.size() == total_count, src, ": line ", line_no, ": ", tok.size(),
              " values, expected ", total_count);
      std::size_t t = 0;
      for (const auto& c : cols) {
        for (int k = 0; k < c.field.count; ++k, ++t) {
          std::uint8_t* dst = point.data() + c.offset + static_cast<std::size_t>(k) * c.field.size;
          const std::string_view s = tok[t];
          bool ok = true;
          auto put = [&]<class T>(T) {
            auto v = parse_number<T>(s);
            if (!v) {
              ok = false;
              return;
            }
            std::memcpy(dst, &*v, sizeof(T));
          };
          const char ty = c.field.type;
          const int sz = c.field.size;
          if (ty == 'F' && c.target == Target::kRgb &&
              s.find_first_of(".eEn") == std::string_view::npos) {
            put(std::uint32_t{});  // PCL writes packed rgb as an unsigned integer in ascii
          } else if (ty == 'F') {
            if (sz == 4)
              put(float{});
            else
              put(double{});
          } else if (ty == 'U') {
            if (sz == 1)
              put(std::uint8_t{});
            else if (sz == 2)
              put(std::uint16_t{});
            else if (sz == 4)
              put(std::uint32_t{});
            else
              put(std::uint64_t{});
          } else {
            if (sz == 1)
              put(std::int8_t{});
            else if (sz == 2)
              put(std::int16_t{});
            else if (sz == 4)
              put(std::int32_t{});
            else
              put(std::int64_t{});
          }
          require(ok, src, ": line ", line_no, ": value '", s, "' of field '", c.field.name,
                  "' is not a valid ", ty, " ", sz);
        }
      }
      // Decode this single point through the same column converters.
      OrganizedCloud one = OrganizedCloud::unorganized(1);
      if (cloud.has_rgb()) one.enable_rgb();
      if (cloud.has_normal()) one.enable_normal();
      if (cloud.has_label()) one.enable_label();
      if (cloud.has_intensity()) one.enable_intensity();
      for (const auto& c : cols) decode_column(c, point.data() + c.offset, point_step, one, src);
      cloud.xyz()[i] = one.xyz()[0];
      if (cloud.has_rgb()) cloud.rgb()[i] = one.rgb()[0];
      if (cloud.has_normal()) cloud.normal()[i] = one.normal()[0];
      if (cloud.has_label()) cloud.label()[i] = one.label()[0];
      if (cloud.has_intensity()) cloud.intensity()[i] = one.intensity()[0];
      ++i;
    }
    require(i == n, src, ": ascii data has ", i, " points, the header says ", n, " (truncated?)");
  }
  return out;
}

PcdFile read_pcd_file(const std::filesystem::path& path) {
  const detail::MappedFile file(path);
  return parse_pcd(file.bytes(), path.string());
}

OrganizedCloud read_pcd(const std::filesystem::path& path) {
  return read_pcd_file(path).cloud;
}

// ---------------------------------------------------------------------------------------------
namespace {

struct OutField {
  const char* name;
  char type;
  // writes the 4-byte value of point i
  std::uint32_t (*get)(const OrganizedCloud&, std::size_t);
};

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

std::vector<OutField> out_fields(const OrganizedCloud& c) {
  std::vector<OutField> f{
      {"x", 'F', [](const OrganizedCloud& k, std::size_t i) { return bits(k.xyz()[i].x()); }},
      {"y", 'F', [](const OrganizedCloud& k, std::size_t i) { return bits(k.xyz()[i].y()); }},
      {"z", 'F', [](const OrganizedCloud& k, std::size_t i) { return bits(k.xyz()[i].z()); }}};
  if (c.has_rgb())
    f.push_back({"rgb", 'F', [](const OrganizedCloud& k, std::size_t i) {
                   const Rgb8 p = k.rgb()[i];
                   return (std::uint32_t{p.r} << 16) | (std::uint32_t{p.g} << 8) | p.b;
                 }});
  if (c.has_normal()) {
    f.push_back({"normal_x", 'F',
                 [](const OrganizedCloud& k, std::size_t i) { return bits(k.normal()[i].x()); }});
    f.push_back({"normal_y", 'F',
                 [](const OrganizedCloud& k, std::size_t i) { return bits(k.normal()[i].y()); }});
    f.push_back({"normal_z", 'F',
                 [](const OrganizedCloud& k, std::size_t i) { return bits(k.normal()[i].z()); }});
  }
  if (c.has_label())
    f.push_back(
        {"label", 'U', [](const OrganizedCloud& k, std::size_t i) { return k.label()[i]; }});
  if (c.has_intensity())
    f.push_back({"intensity", 'F',
                 [](const OrganizedCloud& k, std::size_t i) { return bits(k.intensity()[i]); }});
  return f;
}

}  // namespace

std::vector<std::uint8_t> encode_pcd(const OrganizedCloud& cloud, PcdEncoding encoding,
                                     const std::array<double, 7>& viewpoint) {
  cloud.validate("encode_pcd");
  std::string vp;
  for (double v : viewpoint) {
    require(std::isfinite(v), "encode_pcd: VIEWPOINT value ", v, " is not finite");
    vp += ' ';
    detail::append_number(vp, v);
  }
  const auto fields = out_fields(cloud);
  const std::size_t n = cloud.size();
  std::string head = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& f : fields) head += std::string(" ") + f.name;
  head += "\nSIZE";
  for (std::size_t k = 0; k < fields.size(); ++k) head += " 4";
  head += "\nTYPE";
  for (const auto& f : fields) head += std::string(" ") + f.type;
  head += "\nCOUNT";
  for (std::size_t k = 0; k < fields.size(); ++k) head += " 1";
  head += hemline::to_message("\nWIDTH ", cloud.width(), "\nHEIGHT ", cloud.height(), "\nVIEWPOINT",
                              vp, "\nPOINTS ", n, "\nDATA ", to_string(encoding), "\n");
  std::vector<std::uint8_t> out(head.begin(), head.end());
  const std::size_t nf = fields.size();
  if (encoding == PcdEncoding::kAscii) {
    std::string body;
    body.reserve(n * nf * 8);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < nf; ++k) {
        if (k) body += ' ';
        const std::uint32_t v = fields[k].get(cloud, i);
        if (fields[k].type == 'U' || std::string_view(fields[k].name) == "rgb") {
          body += std::to_string(v);
        } else {
          float fv;
          std::memcpy(&fv, &v, 4);
          detail::append_number(body, fv);
        }
      }
      body += '\n';
    }
    out.insert(out.end(), body.begin(), body.end());
  } else if (encoding == PcdEncoding::kBinary) {
    std::vector<std::uint8_t> body(n * nf * 4);
    std::uint8_t* p = body.data();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < nf; ++k, p += 4) {
        const std::uint32_t v = fields[k].get(cloud, i);
        std::memcpy(p, &v, 4);
      }
    out.insert(out.end(), body.begin(), body.end());
  } else {
    const std::size_t usize = n * nf * 4;
    require(usize <= 0xFFFFFFFFULL, "encode_pcd: cloud too large for binary_compressed (", usize,
            " bytes > 4 GiB)");
    std::vector<std::uint8_t> soa(usize);
    std::uint8_t* p = soa.data();
    for (std::size_t k = 0; k < nf; ++k)
      for (std::size_t i = 0; i < n; ++i, p += 4) {
        const std::uint32_t v = fields[k].get(cloud, i);
        std::memcpy(p, &v, 4);
      }
    std::vector<std::uint8_t> comp(usize + usize / 16 + 64);
    unsigned csize = 0;
    if (usize > 0) {
      csize = lzf_compress(soa.data(), static_cast<unsigned>(usize), comp.data(),
                           static_cast<unsigned>(comp.size()));
      require(csize > 0, "encode_pcd: LZF compression failed");
    }
    const auto cs = static_cast<std::uint32_t>(csize), us = static_cast<std::uint32_t>(usize);
    const auto* csp = reinterpret_cast<const std::uint8_t*>(&cs);
    const auto* usp = reinterpret_cast<const std::uint8_t*>(&us);
    out.insert(out.end(), csp, csp + 4);
    out.insert(out.end(), usp, usp + 4);
    out.insert(out.end(), comp.begin(), comp.begin() + csize);
  }
  return out;
}

void write_pcd(const std::filesystem::path& path, const OrganizedCloud& cloud, PcdEncoding encoding,
               const std::array<double, 7>& viewpoint) {
  detail::write_bytes(path, encode_pcd(cloud, encoding, viewpoint));
}

}  // namespace hemline::io
