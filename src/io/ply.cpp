#include "hemline/io/ply.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "file.hpp"
#include "hemline/core/error.hpp"

namespace hemline::io {

PlyEncoding parse_ply_encoding(std::string_view name) {
  if (name == "ascii") return PlyEncoding::kAscii;
  if (name == "binary" || name == "binary_little_endian") return PlyEncoding::kBinaryLittleEndian;
  fail("PLY encoding '", name, "' is unknown; allowed: ascii, binary (binary_little_endian)");
}

namespace {

enum class Ty { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

std::optional<Ty> type_of(std::string_view s) {
  if (s == "char" || s == "int8") return Ty::kI8;
  if (s == "uchar" || s == "uint8") return Ty::kU8;
  if (s == "short" || s == "int16") return Ty::kI16;
  if (s == "ushort" || s == "uint16") return Ty::kU16;
  if (s == "int" || s == "int32") return Ty::kI32;
  if (s == "uint" || s == "uint32") return Ty::kU32;
  if (s == "float" || s == "float32") return Ty::kF32;
  if (s == "double" || s == "float64") return Ty::kF64;
  return std::nullopt;
}

std::size_t size_of(Ty t) {
  switch (t) {
    case Ty::kI8:
    case Ty::kU8:
      return 1;
    case Ty::kI16:
    case Ty::kU16:
      return 2;
    case Ty::kI32:
    case Ty::kU32:
    case Ty::kF32:
      return 4;
    case Ty::kF64:
      return 8;
  }
  return 0;
}

bool is_integer(Ty t) {
  return t != Ty::kF32 && t != Ty::kF64;
}

std::pair<double, double> range_of(Ty t) {
  switch (t) {
    case Ty::kI8:
      return {-128.0, 127.0};
    case Ty::kU8:
      return {0.0, 255.0};
    case Ty::kI16:
      return {-32768.0, 32767.0};
    case Ty::kU16:
      return {0.0, 65535.0};
    case Ty::kI32:
      return {-2147483648.0, 2147483647.0};
    case Ty::kU32:
      return {0.0, 4294967295.0};
    default:
      return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
}

struct Prop {
  std::string name;
  bool list = false;
  Ty type = Ty::kF32;
  Ty count_type = Ty::kU8;
};
struct Element {
  std::string name;
  std::size_t count = 0;
  std::vector<Prop> props;
  std::size_t line = 0;
};
enum class Format { kAscii, kLE, kBE };

// Reads scalar values from the data section, ascii tokens or binary.
class ValueReader {
 public:
  ValueReader(std::span<const std::uint8_t> data, std::size_t base, Format fmt, std::size_t line,
              const std::string& src)
      : d_(data), base_(base), fmt_(fmt), line_(line), src_(src) {}

  double next(Ty t, const char* what) {
    if (fmt_ == Format::kAscii) return next_ascii(t, what);
    const std::size_t n = size_of(t);
    require(pos_ + n <= d_.size(), src_, ": byte offset ", base_ + pos_,
            ": data ends while reading ", what, " (truncated?)");
    std::uint8_t b[8];
    std::memcpy(b, d_.data() + pos_, n);
    if (fmt_ == Format::kBE) std::reverse(b, b + n);
    pos_ += n;
    switch (t) {
      case Ty::kI8: {
        std::int8_t v;
        std::memcpy(&v, b, 1);
        return v;
      }
      case Ty::kU8:
        return b[0];
      case Ty::kI16: {
        std::int16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Ty::kU16: {
        std::uint16_t v;
        std::memcpy(&v, b, 2);
        return v;
      }
      case Ty::kI32: {
        std::int32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Ty::kU32: {
        std::uint32_t v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Ty::kF32: {
        float v;
        std::memcpy(&v, b, 4);
        return v;
      }
      case Ty::kF64: {
        double v;
        std::memcpy(&v, b, 8);
        return v;
      }
    }
    return 0;
  }
  // Ascii elements are one per line; call at the start of each element.
  void begin_item() {
    if (fmt_ != Format::kAscii) return;
    // Move to the next non-empty line.
    while (pos_ < d_.size()) {
      if (tokens_left_ > 0) {
        fail(src_, ": line ", line_, ": ", tokens_left_, " extra value(s) after the element");
      }
      std::size_t end = pos_;
      while (end < d_.size() && d_[end] != '\n') ++end;
      ++line_;
      std::string_view l(reinterpret_cast<const char*>(d_.data()) + pos_, end - pos_);
      pos_ = end < d_.size() ? end + 1 : end;
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      toks_ = detail::split_blanks(l);
      ti_ = 0;
      tokens_left_ = toks_.size();
      if (!toks_.empty()) return;
    }
    fail(src_, ": line ", line_, ": data ends early (truncated?)");
  }
  void end_item() {
    if (fmt_ == Format::kAscii && tokens_left_ > 0)
      fail(src_, ": line ", line_, ": ", tokens_left_, " extra value(s) after the element");
  }
  std::size_t remaining() const { return d_.size() - pos_; }
  /// After the last element: nothing but (for ascii) blank space may follow.
  void check_end() {
    if (fmt_ != Format::kAscii) {
      require(pos_ == d_.size(), src_, ": byte offset ", base_ + pos_, ": ", d_.size() - pos_,
              " bytes past the elements the header declares");
      return;
    }
    for (std::size_t i = pos_; i < d_.size(); ++i) {
      const char c = static_cast<char>(d_[i]);
      require(c == ' ' || c == '\t' || c == '\r' || c == '\n', src_, ": after line ", line_,
              ": data past the elements the header declares");
    }
  }
  std::size_t offset() const { return base_ + pos_; }
  Format format() const { return fmt_; }

 private:
  double next_ascii(Ty t, const char* what) {
    require(ti_ < toks_.size(), src_, ": line ", line_, ": missing value for ", what);
    const std::string_view s = toks_[ti_++];
    --tokens_left_;
    double v = 0;
    const char* b = s.data();
    if (!s.empty() && s.front() == '+') ++b;
    auto r = std::from_chars(b, s.data() + s.size(), v);
    require(r.ec == std::errc() && r.ptr == s.data() + s.size(), src_, ": line ", line_, ": '", s,
            "' is not a number (", what, ")");
    if (is_integer(t)) {
      require(std::isfinite(v) && v == std::floor(v), src_, ": line ", line_, ": '", s,
              "' is not an integer (", what, ")");
      const auto [lo, hi] = range_of(t);
      require(v >= lo && v <= hi, src_, ": line ", line_, ": ", what, " = ", s,
              " is outside the range of its type [", lo, ", ", hi, "]");
    }
    return v;
  }

  std::span<const std::uint8_t> d_;
  std::size_t base_;
  std::size_t pos_ = 0;
  Format fmt_;
  std::size_t line_;
  const std::string& src_;
  std::vector<std::string_view> toks_;
  std::size_t ti_ = 0;
  std::size_t tokens_left_ = 0;
};

}  // namespace

PlyFile parse_ply(std::span<const std::uint8_t> bytes, const std::string& src) {
  // ---- header ----
  std::size_t pos = 0, line_no = 0;
  const auto* text = reinterpret_cast<const char*>(bytes.data());
  auto next_line = [&]() -> std::optional<std::string_view> {
    if (pos >= bytes.size()) return std::nullopt;
    std::size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n') ++end;
    ++line_no;
    std::string_view l(text + pos, end - pos);
    pos = end < bytes.size() ? end + 1 : end;
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  };
  auto first = next_line();
  require(first && *first == "ply", src, ": line 1: not a PLY file (expected 'ply')");
  std::optional<Format> fmt;
  std::vector<Element> elements;
  int org_w = -1, org_h = -1;
  bool ended = false;
  while (auto l = next_line()) {
    const auto tok = detail::split_blanks(*l);
    if (tok.empty()) continue;
    const auto where = [&] { return hemline::to_message(src, ": header line ", line_no); };
    const std::string_view key = tok[0];
    if (key == "format") {
      require(tok.size() == 3, where(), ": 'format' takes a format and a version");
      if (tok[1] == "ascii")
        fmt = Format::kAscii;
      else if (tok[1] == "binary_little_endian")
        fmt = Format::kLE;
      else if (tok[1] == "binary_big_endian")
        fmt = Format::kBE;
      else
        fail(where(), ": format '", tok[1],
             "' is unknown; expected ascii, binary_little_endian or binary_big_endian");
      require(tok[2] == "1.0", where(), ": PLY version '", tok[2], "' is not 1.0");
    } else if (key == "comment" || key == "obj_info") {
      if (tok.size() == 4 && tok[1] == "hemline_organized") {
        int w = -1, h = -1;
        std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), w);
        std::from_chars(tok[3].data(), tok[3].data() + tok[3].size(), h);
        require(w >= 0 && h >= 0, where(), ": bad hemline_organized size");
        org_w = w;
        org_h = h;
      }
    } else if (key == "element") {
      require(tok.size() == 3, where(), ": 'element' takes a name and a count");
      unsigned long long c = 0;
      auto r = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), c);
      require(r.ec == std::errc() && r.ptr == tok[2].data() + tok[2].size(), where(),
              ": element count '", tok[2], "' is not a non-negative integer");
      elements.push_back(Element{std::string(tok[1]), static_cast<std::size_t>(c), {}, line_no});
    } else if (key == "property") {
      require(!elements.empty(), where(), ": 'property' before any 'element'");
      Prop p;
      if (tok.size() == 5 && tok[1] == "list") {
        auto ct = type_of(tok[2]), it = type_of(tok[3]);
        require(ct && it && is_integer(*ct) && is_integer(*it), where(), ": list types '", tok[2],
                "' / '", tok[3], "' must be integer PLY types");
        p = Prop{std::string(tok[4]), true, *it, *ct};
      } else {
        require(tok.size() == 3, where(), ": 'property' takes a type and a name (or 'list' ...)");
        auto t = type_of(tok[1]);
        require(t.has_value(), where(), ": property type '", tok[1],
                "' is unknown; allowed: char uchar short ushort int uint float double (and "
                "intN/uintN/floatN)");
        p = Prop{std::string(tok[2]), false, *t, Ty::kU8};
      }
      elements.back().props.push_back(p);
    } else if (key == "end_header") {
      ended = true;
      break;
    } else {
      fail(where(), ": unknown header keyword '", key,
           "'; allowed: format comment obj_info element property end_header");
    }
  }
  require(ended, src, ": no 'end_header' (truncated or not a PLY file)");
  require(fmt.has_value(), src, ": header has no 'format' line");

  // ---- data ----
  PlyFile out;
  ValueReader rd(bytes.subspan(pos), pos, *fmt, line_no, src);
  bool have_vertices = false;
  for (const auto& el : elements) {
    // Guard allocations: every item takes at least min_bytes in the data section.
    std::size_t min_bytes = 0;
    for (const auto& p : el.props) min_bytes += p.list ? size_of(p.count_type) : size_of(p.type);
    if (*fmt == Format::kAscii) min_bytes = el.props.empty() ? 0 : 2;
    require(min_bytes == 0 || el.count <= rd.remaining() / min_bytes, src, ": element '", el.name,
            "' (header line ", el.line, ") claims ", el.count, " items but only ", rd.remaining(),
            " bytes of data are left (truncated?)");
    if (el.name == "vertex") {
      require(!have_vertices, src, ": two 'vertex' elements");
      have_vertices = true;
      enum T { X, Y, Z, NX, NY, NZ, R, G, B, LABEL, INTENSITY, SKIP };
      std::vector<int> tgt;
      bool seen[11] = {};
      for (const auto& p : el.props) {
        int t = SKIP;
        const std::string& n = p.name;
        if (n == "x")
          t = X;
        else if (n == "y")
          t = Y;
        else if (n == "z")
          t = Z;
        else if (n == "nx" || n == "normal_x")
          t = NX;
        else if (n == "ny" || n == "normal_y")
          t = NY;
        else if (n == "nz" || n == "normal_z")
          t = NZ;
        else if (n == "red" || n == "diffuse_red")
          t = R;
        else if (n == "green" || n == "diffuse_green")
          t = G;
        else if (n == "blue" || n == "diffuse_blue")
          t = B;
        else if (n == "label")
          t = LABEL;
        else if (n == "intensity" || n == "scalar_intensity")
          t = INTENSITY;
        if (t != SKIP) {
          require(!p.list, src, ": vertex property '", n, "' must not be a list");
          require(!seen[t], src, ": vertex property '", n, "' appears twice");
          seen[t] = true;
          if (t >= R && t <= B)
            require(p.type == Ty::kU8, src, ": vertex colour '", n, "' must be uchar");
          if (t == LABEL)
            require(is_integer(p.type), src, ": vertex label must be an integer type");
        } else {
          out.ignored.push_back("vertex." + n);
        }
        tgt.push_back(t);
      }
      require(seen[X] && seen[Y] && seen[Z], src, ": vertex element lacks x, y or z");
      const std::size_t n = el.count;
      OrganizedCloud& c = out.cloud;
      c = OrganizedCloud::unorganized(n);
      out.mesh.vertices.assign(n, Eigen::Vector3d::Zero());
      const bool has_n = seen[NX] || seen[NY] || seen[NZ];
      const bool has_c = seen[R] || seen[G] || seen[B];
      if (has_n) {
        c.enable_normal();
        out.mesh.normals.assign(n, Eigen::Vector3d::Constant(std::nan("")));
      }
      if (has_c) {
        c.enable_rgb();
        out.mesh.colors.assign(n, Rgb8{});
      }
      if (seen[LABEL]) c.enable_label();
      if (seen[INTENSITY]) c.enable_intensity();
      for (std::size_t i = 0; i < n; ++i) {
        rd.begin_item();
        for (std::size_t k = 0; k < el.props.size(); ++k) {
          const Prop& p = el.props[k];
          if (p.list) {
            const double cnt = rd.next(p.count_type, "list count");
            require(cnt >= 0 && cnt <= 1e6, src, ": byte offset ", rd.offset(), ": bad list count ",
                    cnt);
            for (int j = 0; j < static_cast<int>(cnt); ++j) rd.next(p.type, p.name.c_str());
            continue;
          }
          const double v = rd.next(p.type, p.name.c_str());
          switch (tgt[k]) {
            case X:
            case Y:
            case Z:
              out.mesh.vertices[i][tgt[k]] = v;
              break;
            case NX:
            case NY:
            case NZ:
              out.mesh.normals[i][tgt[k] - NX] = v;
              break;
            case R:
              out.mesh.colors[i].r = static_cast<std::uint8_t>(v);
              break;
            case G:
              out.mesh.colors[i].g = static_cast<std::uint8_t>(v);
              break;
            case B:
              out.mesh.colors[i].b = static_cast<std::uint8_t>(v);
              break;
            case LABEL:
              require(v >= 0 && v <= 4294967295.0, src, ": vertex ", i, ": label ", v,
                      " is not a 32-bit unsigned value");
              c.label()[i] = static_cast<std::uint32_t>(v);
              break;
            case INTENSITY:
              c.intensity()[i] = static_cast<float>(v);
              break;
            default:
              break;
          }
        }
        rd.end_item();
        c.xyz()[i] = out.mesh.vertices[i].cast<float>();
        if (has_n) c.normal()[i] = out.mesh.normals[i].cast<float>();
        if (has_c) c.rgb()[i] = out.mesh.colors[i];
      }
    } else if (el.name == "face") {
      int idx_prop = -1;
      for (std::size_t k = 0; k < el.props.size(); ++k) {
        const auto& p = el.props[k];
        if ((p.name == "vertex_indices" || p.name == "vertex_index") && p.list)
          idx_prop = static_cast<int>(k);
        else
          out.ignored.push_back("face." + p.name);
      }
      require(idx_prop >= 0 || el.count == 0, src, ": face element (header line ", el.line,
              ") has no list property vertex_indices");
      require(have_vertices, src, ": 'face' element before the 'vertex' element");
      const auto nv = static_cast<long long>(out.mesh.vertices.size());
      for (std::size_t f = 0; f < el.count; ++f) {
        rd.begin_item();
        std::vector<int> poly;
        for (std::size_t k = 0; k < el.props.size(); ++k) {
          const Prop& p = el.props[k];
          if (!p.list) {
            rd.next(p.type, p.name.c_str());
            continue;
          }
          const double cnt = rd.next(p.count_type, "list count");
          require(cnt >= 0 && cnt <= 1e6, src, ": face ", f, ": bad vertex count ", cnt);
          for (int j = 0; j < static_cast<int>(cnt); ++j) {
            const double v = rd.next(p.type, "vertex index");
            if (static_cast<int>(k) == idx_prop) {
              require(v >= 0 && v < static_cast<double>(nv), src, ": face ", f,
                      " references vertex ", v, " (", nv, " vertices)");
              poly.push_back(static_cast<int>(v));
            }
          }
        }
        rd.end_item();
        require(poly.size() >= 3, src, ": face ", f, " has ", poly.size(),
                " vertices; at least 3 are needed");
        for (std::size_t j = 1; j + 1 < poly.size(); ++j)
          out.mesh.triangles.emplace_back(poly[0], poly[j], poly[j + 1]);
      }
    } else {
      out.ignored.push_back("element " + el.name);
      if (el.props.empty()) continue;  // items without properties hold no data (and may be "many")
      for (std::size_t i = 0; i < el.count; ++i) {
        rd.begin_item();
        for (const auto& p : el.props) {
          if (p.list) {
            const double cnt = rd.next(p.count_type, "list count");
            require(cnt >= 0 && cnt <= 1e6, src, ": element '", el.name, "': bad list count ", cnt);
            for (int j = 0; j < static_cast<int>(cnt); ++j) rd.next(p.type, p.name.c_str());
          } else {
            rd.next(p.type, p.name.c_str());
          }
        }
        rd.end_item();
      }
    }
  }
  // Data past the elements the header declares is an error, as in PCD: the header and the data
  // disagree (an edited count, a concatenation), and nothing is silently ignored.
  rd.check_end();
  if (org_w >= 0 &&
      static_cast<std::size_t>(org_w) * static_cast<std::size_t>(org_h) == out.cloud.size())
    out.cloud.reshape(org_w, org_h);
  return out;
}

PlyFile read_ply(const std::filesystem::path& path) {
  const detail::MappedFile file(path);
  return parse_ply(file.bytes(), path.string());
}

// ---------------------------------------------------------------------------------------------
namespace {

class Writer {
 public:
  explicit Writer(PlyEncoding e) : ascii_(e == PlyEncoding::kAscii) {}
  template <class T>
  void put(T v) {
    if (ascii_) {
      if (!first_) text_ += ' ';
      first_ = false;
      if constexpr (std::is_floating_point_v<T>)
        detail::append_number(text_, v);
      else
        text_ += std::to_string(static_cast<long long>(v));
    } else {
      const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
      bin_.insert(bin_.end(), p, p + sizeof(T));
    }
  }
  void end_item() {
    if (ascii_) {
      text_ += '\n';
      first_ = true;
    }
  }
  std::vector<std::uint8_t> finish(const std::string& header) {
    std::vector<std::uint8_t> out(header.begin(), header.end());
    if (ascii_)
      out.insert(out.end(), text_.begin(), text_.end());
    else
      out.insert(out.end(), bin_.begin(), bin_.end());
    return out;
  }

 private:
  bool ascii_;
  bool first_ = true;
  std::string text_;
  std::vector<std::uint8_t> bin_;
};

std::string header_start(PlyEncoding e) {
  static_assert(std::endian::native == std::endian::little, "PLY writer assumes little-endian");
  return std::string("ply\nformat ") +
         (e == PlyEncoding::kAscii ? "ascii" : "binary_little_endian") +
         " 1.0\ncomment written by hemline\n";
}

}  // namespace

std::vector<std::uint8_t> encode_ply(const OrganizedCloud& cloud, PlyEncoding e) {
  cloud.validate("encode_ply");
  std::string h = header_start(e);
  if (cloud.is_organized())
    h +=
        hemline::to_message("comment hemline_organized ", cloud.width(), " ", cloud.height(), "\n");
  h += hemline::to_message("element vertex ", cloud.size(),
                           "\nproperty float x\nproperty float y\nproperty float z\n");
  if (cloud.has_normal()) h += "property float nx\nproperty float ny\nproperty float nz\n";
  if (cloud.has_rgb()) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (cloud.has_label()) h += "property uint label\n";
  if (cloud.has_intensity()) h += "property float intensity\n";
  h += "end_header\n";
  Writer w(e);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) w.put(cloud.xyz()[i][k]);
    if (cloud.has_normal())
      for (int k = 0; k < 3; ++k) w.put(cloud.normal()[i][k]);
    if (cloud.has_rgb()) {
      w.put(cloud.rgb()[i].r);
      w.put(cloud.rgb()[i].g);
      w.put(cloud.rgb()[i].b);
    }
    if (cloud.has_label()) w.put(cloud.label()[i]);
    if (cloud.has_intensity()) w.put(cloud.intensity()[i]);
    w.end_item();
  }
  return w.finish(h);
}

std::vector<std::uint8_t> encode_ply(const TriangleMesh& mesh, PlyEncoding e) {
  mesh.validate("encode_ply");
  std::string h = header_start(e);
  h += hemline::to_message("element vertex ", mesh.vertices.size(),
                           "\nproperty double x\nproperty double y\nproperty double z\n");
  if (!mesh.normals.empty()) h += "property double nx\nproperty double ny\nproperty double nz\n";
  if (!mesh.colors.empty()) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  h += hemline::to_message("element face ", mesh.triangles.size(),
                           "\nproperty list uchar int vertex_indices\nend_header\n");
  Writer w(e);
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int k = 0; k < 3; ++k) w.put(mesh.vertices[i][k]);
    if (!mesh.normals.empty())
      for (int k = 0; k < 3; ++k) w.put(mesh.normals[i][k]);
    if (!mesh.colors.empty()) {
      w.put(mesh.colors[i].r);
      w.put(mesh.colors[i].g);
      w.put(mesh.colors[i].b);
    }
    w.end_item();
  }
  for (const auto& t : mesh.triangles) {
    w.put(std::uint8_t{3});
    for (int k = 0; k < 3; ++k) w.put(static_cast<std::int32_t>(t[k]));
    w.end_item();
  }
  return w.finish(h);
}

void write_ply(const std::filesystem::path& path, const OrganizedCloud& cloud, PlyEncoding e) {
  detail::write_bytes(path, encode_ply(cloud, e));
}
void write_ply(const std::filesystem::path& path, const TriangleMesh& mesh, PlyEncoding e) {
  detail::write_bytes(path, encode_ply(mesh, e));
}

}  // namespace hemline::io
