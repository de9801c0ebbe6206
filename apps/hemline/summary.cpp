#include <cstdlib>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/camera_json.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/io/sequence.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string lower_ext(const fs::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

json box_json(const Eigen::AlignedBox3f& b) {
  if (b.isEmpty()) return nullptr;
  return json{{"min", {b.min().x(), b.min().y(), b.min().z()}},
              {"max", {b.max().x(), b.max().y(), b.max().z()}}};
}
json box_json(const Eigen::AlignedBox3d& b) {
  return box_json(Eigen::AlignedBox3f(b.cast<float>()));
}

json cloud_json(const OrganizedCloud& c) {
  return json{{"width", c.width()},
              {"height", c.height()},
              {"organized", c.is_organized()},
              {"points", c.size()},
              {"valid_points", c.count_valid()},
              {"bounds", box_json(c.bounds())},
              {"channels", c.fields()}};
}

json camera_json(const Camera& cam) {
  const auto& K = cam.intrinsics();
  return json{{"width", K.width},
              {"height", K.height},
              {"fx", K.fx},
              {"fy", K.fy},
              {"cx", K.cx},
              {"cy", K.cy},
              {"hfov_deg", K.hfov_deg()},
              {"vfov_deg", K.vfov_deg()}};
}

}  // namespace

json summarize_path(const fs::path& path) {
  std::error_code ec;
  require(fs::exists(path, ec), path.string(), ": no such file or directory");
  json s{{"path", path.string()}};
  if (fs::is_directory(path, ec)) {
    require(io::is_sequence_dir(path), path.string(),
            ": directory is not a hemline sequence (no sequence.json)");
    io::SequenceReader seq(path);
    s["type"] = "sequence";
    s["frames"] = seq.size();
    s["camera"] = camera_json(seq.camera());
    if (seq.size() > 0) {
      s["duration_s"] = seq.entry(seq.size() - 1).time_s - seq.entry(0).time_s;
      const Frame f = seq.frame(0);
      s["first_frame"] = cloud_json(f.cloud);
      s["first_frame"]["has_color"] = !f.color.empty();
      s["first_frame"]["has_depth"] = !f.depth.empty();
      s["first_frame"]["meta"] = json::parse(seq.entry(0).meta_json);
    }
    return s;
  }
  const std::string ext = lower_ext(path);
  if (ext == ".pcd") {
    const io::PcdFile f = io::read_pcd_file(path);
    s["type"] = "pcd";
    s["encoding"] = std::string(io::to_string(f.header.encoding));
    json fields = json::array();
    for (const auto& fl : f.header.fields)
      fields.push_back(json{{"name", fl.name},
                            {"size", fl.size},
                            {"type", std::string(1, fl.type)},
                            {"count", fl.count}});
    s["fields"] = fields;
    s["ignored_fields"] = f.ignored_fields;
    s.update(cloud_json(f.cloud));
  } else if (ext == ".ply") {
    const io::PlyFile f = io::read_ply(path);
    const bool mesh = !f.mesh.triangles.empty();
    s["type"] = mesh ? "ply-mesh" : "ply-cloud";
    s.update(cloud_json(f.cloud));
    s["faces"] = f.mesh.triangles.size();
    s["ignored"] = f.ignored;
  } else if (ext == ".obj") {
    const TriangleMesh m = io::read_obj(path);
    s["type"] = "obj-mesh";
    s["vertices"] = m.vertices.size();
    s["faces"] = m.triangles.size();
    s["bounds"] = box_json(m.bounds());
  } else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    const io::ImageInfo m = io::read_image_info(path);
    s["type"] = "image";
    s["width"] = m.width;
    s["height"] = m.height;
    s["channels"] = m.channels;
    s["bits"] = m.bits;
    if (m.channels == 1 && m.bits == 16) {
      s["kind"] = "depth (16-bit, 0 = invalid)";
      s["valid_pixels"] = m.nonzero;
      if (m.nonzero) s["value_range"] = {m.min_nonzero, m.max_nonzero};
    } else {
      s["kind"] = "colour";
    }
  } else if (ext == ".json") {
    if (path.filename() == "sequence.json") return summarize_path(path.parent_path());
    const Camera cam = io::read_camera_json(path);
    s["type"] = "camera";
    s["camera"] = camera_json(cam);
  } else {
    fail(path.string(), ": unknown file type '", ext,
         "'; hemline reads .pcd .ply .obj .png .jpg camera .json and sequence directories");
  }
  return s;
}

std::string summary_text(const json& s) {
  std::ostringstream os;
  for (const auto& [k, v] : s.items()) {
    os << k << ": ";
    if (v.is_string())
      os << v.get<std::string>();
    else
      os << v.dump();
    os << "\n";
  }
  return os.str();
}

fs::path shared_data_dir() {
  std::error_code ec;
  if (const char* env = std::getenv("HEMLINE_SHARED_DATA"); env && *env) {
    if (fs::is_directory(env, ec)) return env;
  }
  const fs::path def = HEMLINE_DEFAULT_SHARED_DATA;
  if (fs::is_directory(def, ec)) return fs::weakly_canonical(def, ec);
  return {};
}

nlohmann::json read_json_file(const fs::path& file) {
  std::ifstream in(file);
  require(in.good(), file.string(), ": cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InvalidArgument(file.string() + ": not JSON (" + e.what() + ")");
  }
}

}  // namespace hemline::cli

namespace hemline::cli {

void write_png(const std::filesystem::path& path, const cv::Mat& bgr) {
  std::vector<std::uint8_t> buf;
  require(cv::imencode(".png", bgr, buf), path.string(), ": cannot encode the image as PNG");
  io::write_file_atomic(path, buf);
}

std::function<void(const task::StudyProgress&)> progress_printer(
    const std::string& noun, std::function<std::string(const nlohmann::json&)> describe) {
  return [noun, describe = std::move(describe)](const task::StudyProgress& p) {
    const task::TrialRecord& r = *p.last;
    std::cout << "[" << p.done << "/" << p.total << "] ";
    if (!r.ok()) {
      std::cout << noun << " " << r.index << ": ERROR " << r.error << "\n" << std::flush;
      return;
    }
    std::cout << describe(nlohmann::json::parse(r.result)) << (r.kept ? " (kept)" : "") << "   "
              << task::format_duration(p.elapsed_s);
    if (p.eta_s >= 0 && p.done < p.total)
      std::cout << ", ~" << task::format_duration(p.eta_s) << " left";
    std::cout << "\n" << std::flush;
  };
}

std::string set_option_json(const std::string& kv) {
  const auto eq = kv.find('=');
  require(eq != std::string::npos && eq > 0, "--set '", kv,
          "': expected KEY=VALUE (e.g. held.min_facing=0.3)");
  const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
  nlohmann::json value;
  try {
    value = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    value = text;  // a bare word: a string setting
  }
  std::vector<std::string> path{""};
  for (char c : key)
    if (c == '.')
      path.emplace_back();
    else
      path.back().push_back(c);
  for (const auto& p : path) require(!p.empty(), "--set '", kv, "': empty key in '", key, "'");
  for (auto it = path.rbegin(); it != path.rend(); ++it) value = nlohmann::json{{*it, value}};
  return value.dump();
}

}  // namespace hemline::cli
