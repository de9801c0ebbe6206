#include "hemline/sim/scene.hpp"

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/robot/pattern.hpp"

namespace hemline::sim {
namespace {

using io::strict::check_keys;
using io::strict::get_array;
using io::strict::get_number;
using io::strict::get_string;
using io::strict::get_vec3;
using io::strict::json;

Eigen::Vector2d vec2(const json& j, const char* key, const std::string& where) {
  const auto a = get_array<2>(j, key, where);
  return {a[0], a[1]};
}

double number_or(const json& j, const char* key, double fallback, const std::string& where) {
  return j.contains(key) ? get_number(j, key, where) : fallback;
}

Rgb8 color(const json& j, const char* key, const std::string& where) {
  const auto c = get_array<3>(j, key, where);
  for (double v : c)
    require(v >= 0 && v <= 255, where, ": '", key, "' components must lie in 0..255");
  return Rgb8{static_cast<std::uint8_t>(c[0]), static_cast<std::uint8_t>(c[1]),
              static_cast<std::uint8_t>(c[2])};
}

Texture texture(const json& j, const Texture& fallback, const std::string& where) {
  Texture t = fallback;
  check_keys(j, {"kind", "color", "color2", "scale", "axis", "seed"}, where);
  if (j.contains("kind")) t.kind = texture_kind(get_string(j, "kind", where));
  if (j.contains("color")) t.color = color(j, "color", where);
  if (j.contains("color2")) t.color2 = color(j, "color2", where);
  t.scale = number_or(j, "scale", t.scale, where);
  if (j.contains("axis")) t.axis = get_vec3(j, "axis", where);
  if (j.contains("seed"))
    t.seed = static_cast<std::uint32_t>(io::strict::get_int(j, "seed", where));
  t.validate(where);
  return t;
}

Eigen::Matrix3d yaw(double deg) {
  return Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// A mesh file's signed axis ("+x", "-y", …) as a unit vector.
Eigen::Vector3d signed_axis(const std::string& text, const std::string& where) {
  require(
      text.size() == 2 && (text[0] == '+' || text[0] == '-') && text[1] >= 'x' && text[1] <= 'z',
      where, " '", text, "' must be one of +x, -x, +y, -y, +z, -z");
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  a[text[1] - 'x'] = text[0] == '+' ? 1.0 : -1.0;
  return a;
}

// A basket: bottom and four walls (outer size, wall thickness), open at the top.
std::vector<Shape> basket(const Eigen::Vector3d& c, const Eigen::Vector3d& size, double wall,
                          double yaw_deg) {
  const Eigen::Matrix3d R = yaw(yaw_deg);
  const Eigen::Vector3d h = 0.5 * size;
  auto box = [&](const Eigen::Vector3d& local_center, const Eigen::Vector3d& half) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() = c + R * local_center;
    return Shape{BoxShape{X, half}};
  };
  const double w = 0.5 * wall;
  return {box({0, 0, -h.z() + w}, {h.x(), h.y(), w}), box({h.x() - w, 0, 0}, {w, h.y(), h.z()}),
          box({-h.x() + w, 0, 0}, {w, h.y(), h.z()}),
          box({0, h.y() - w, 0}, {h.x() - wall, w, h.z()}),
          box({0, -h.y() + w, 0}, {h.x() - wall, w, h.z()})};
}

SceneObject parse_object(const json& j, const std::string& where,
                         const std::filesystem::path& base_dir) {
  SceneObject o;
  require(j.is_object(), where, ": expected a JSON object");
  o.type = get_string(j, "type", where);
  o.name = j.contains("name") ? get_string(j, "name", where) : o.type;
  const std::string w = where + " ('" + o.name + "')";
  o.texture = Texture::solid(Rgb8{225, 225, 215});
  if (o.type == "ellipsoid") {
    check_keys(j, {"name", "type", "center", "radii", "yaw_deg", "texture"}, w);
    o.shapes.push_back(EllipsoidShape{get_vec3(j, "center", w), yaw(number_or(j, "yaw_deg", 0, w)),
                                      get_vec3(j, "radii", w)});
  } else if (o.type == "sphere") {
    check_keys(j, {"name", "type", "center", "radius", "texture"}, w);
    o.shapes.push_back(SphereShape{get_vec3(j, "center", w), get_number(j, "radius", w)});
  } else if (o.type == "cylinder" || o.type == "capsule") {
    check_keys(j, {"name", "type", "a", "b", "radius", "texture"}, w);
    const Eigen::Vector3d a = get_vec3(j, "a", w), b = get_vec3(j, "b", w);
    const double r = get_number(j, "radius", w);
    if (o.type == "cylinder") {
      o.shapes.push_back(CylinderShape{a, b, r});
    } else {
      o.shapes.push_back(CapsuleShape{a, b, r});
    }
  } else if (o.type == "box") {
    check_keys(j, {"name", "type", "center", "size", "yaw_deg", "texture"}, w);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = yaw(number_or(j, "yaw_deg", 0, w));
    X.translation() = get_vec3(j, "center", w);
    o.shapes.push_back(BoxShape{X, 0.5 * get_vec3(j, "size", w)});
  } else if (o.type == "basket") {
    check_keys(j, {"name", "type", "center", "size", "wall", "yaw_deg", "texture"}, w);
    const Eigen::Vector3d size = get_vec3(j, "size", w);
    const double wall = number_or(j, "wall", 0.006, w);
    require(wall > 0 && 2 * wall < size.minCoeff(), w, ": basket wall ", wall,
            " must be > 0 and thinner than half the basket");
    o.shapes = basket(get_vec3(j, "center", w), size, wall, number_or(j, "yaw_deg", 0, w));
    o.texture = Texture::solid(Rgb8{170, 120, 60});
  } else if (o.type == "mesh") {
    check_keys(
        j, {"name", "type", "file", "position", "scale", "yaw_deg", "up", "front", "texture"}, w);
    const auto path = resolve_scene_path(get_string(j, "file", w), base_dir);
    const std::string ext = path.extension().string();
    require(ext == ".obj" || ext == ".ply", w, ": mesh file ", path.string(),
            " must be .obj or .ply");
    TriangleMesh m = ext == ".obj" ? io::read_obj(path) : io::read_ply(path).mesh;
    require(!m.triangles.empty(), w, ": mesh file ", path.string(), " has no triangles");
    const double scale = number_or(j, "scale", 1.0, w);
    require(scale > 0, w, ": scale ", scale, " must be > 0");
    // The file's axes that point up (world +z) and to the front (world +x before the yaw).
    const Eigen::Vector3d up =
        signed_axis(j.contains("up") ? get_string(j, "up", w) : "+z", w + ": up");
    const Eigen::Vector3d front =
        signed_axis(j.contains("front") ? get_string(j, "front", w) : "+x", w + ": front");
    require(std::abs(up.dot(front)) < 0.5, w, ": up and front must be different axes");
    Eigen::Matrix3d file_to_world;  // rows: the world's x, y, z in file coordinates
    file_to_world.row(0) = front.transpose();
    file_to_world.row(1) = up.cross(front).transpose();
    file_to_world.row(2) = up.transpose();
    const Eigen::Matrix3d R = yaw(number_or(j, "yaw_deg", 0, w));
    const Eigen::Vector3d p = get_vec3(j, "position", w);
    // The mesh turned upright (an exact permutation of axes); its bounding-box bottom centre
    // goes to `position`, the yaw turns it about that point.
    for (auto& v : m.vertices) v = file_to_world * (scale * v);
    const Eigen::AlignedBox3d b = m.bounds();
    const Eigen::Vector3d anchor(b.center().x(), b.center().y(), b.min().z());
    for (auto& v : m.vertices) v = p + R * (v - anchor);
    m.normals.clear();
    o.shapes.push_back(MeshShape{std::make_shared<const MeshCollider>(m)});
  } else {
    fail(w, ": unknown object type '", o.type,
         "'; allowed: ellipsoid, sphere, cylinder, capsule, box, basket, mesh");
  }
  if (j.contains("texture")) o.texture = texture(j.at("texture"), o.texture, w + ".texture");
  for (const auto& s : o.shapes) validate(s);
  return o;
}

GarmentPlacement parse_garment(const json& j, const std::string& where) {
  check_keys(j,
             {"name", "kind", "position", "yaw_deg", "drop_height", "spacing", "dims", "material",
              "texture"},
             where);
  GarmentPlacement g;
  g.kind = garment_kind(get_string(j, "kind", where));
  g.name = j.contains("name") ? get_string(j, "name", where) : to_string(g.kind);
  const std::string w = where + " ('" + g.name + "')";
  if (j.contains("position")) g.position = vec2(j, "position", w);
  g.yaw_deg = number_or(j, "yaw_deg", 0, w);
  g.drop_height = number_or(j, "drop_height", 0, w);
  require(g.drop_height >= 0 && g.drop_height <= 1, w, ": drop_height ", g.drop_height,
          " must lie in [0, 1] m");
  g.options.spacing = number_or(j, "spacing", 0.01, w);
  if (j.contains("dims")) {
    const json& d = j.at("dims");
    require(d.is_object(), w, ": 'dims' must be an object");
    for (const auto& [k, v] : d.items()) {
      require(v.is_number(), w, ": dims '", k, "' must be a number");
      g.options.dims[k] = v.get<double>();
    }
  }
  const std::string mat = j.contains("material") ? get_string(j, "material", w)
                          : (g.kind == GarmentKind::Pants || g.kind == GarmentKind::Sweater)
                              ? "woven"
                              : "knit";
  require(mat == "knit" || mat == "woven", w, ": material '", mat,
          "' is unknown; allowed: knit, woven");
  g.material = mat == "knit" ? knit_material() : woven_material();
  if (j.contains("texture")) g.texture = texture(j.at("texture"), g.texture, w + ".texture");
  return g;
}

}  // namespace

std::filesystem::path resolve_scene_path(const std::string& path,
                                         const std::filesystem::path& base_dir) {
  if (path.rfind("shared:", 0) == 0) {
    const char* env = std::getenv("HEMLINE_SHARED_DATA");
    const std::filesystem::path root =
        env && *env ? std::filesystem::path(env) : std::filesystem::path("../shared/data");
    return root / path.substr(7);
  }
  const std::filesystem::path p(path);
  return p.is_absolute() || base_dir.empty() ? p : base_dir / p;
}

std::filesystem::path default_urdf() {
  std::vector<std::filesystem::path> candidates;
  if (const char* env = std::getenv("HEMLINE_DATA"); env && *env)
    candidates.emplace_back(std::filesystem::path(env) / "robot/bimanual.urdf");
  candidates.emplace_back(std::filesystem::path(HEMLINE_DATA_DIR) / "robot/bimanual.urdf");
  candidates.emplace_back("data/robot/bimanual.urdf");
  for (const auto& c : candidates)
    if (std::filesystem::exists(c)) return c;
  fail("default robot URDF not found (looked in $HEMLINE_DATA/robot, ", HEMLINE_DATA_DIR,
       "/robot and ./data/robot); give \"robot\": {\"urdf\": ...}");
}

void SceneDescription::validate() const {
  require(table_half_size.allFinite() && table_half_size.minCoeff() > 0, source,
          ": table half size must be > 0");
  kinect.validate(source + ": kinect");
  require(kinect_distance > 0 && std::abs(kinect_elevation_deg) < 90, source,
          ": kinect distance must be > 0 and |elevation| < 90 degrees");
  require(grip_force > 0 && grasp_reach > 0, source, ": grip_force and grasp_reach must be > 0");
  require(std::isfinite(finger_span) && finger_span >= 0, source, ": finger_span = ", finger_span,
          " must be >= 0");
  try {
    const robot::DescriptionPattern check(cloth_contact);
  } catch (const InvalidArgument& e) {
    fail(source, ": robot.cloth_contact: ", e.what());
  }
  require(candy.count >= 0 && candy.count <= 500 && candy.radius > 0, source,
          ": candy count must be in 0..500 and radius > 0");
  require(jitter_position >= 0 && jitter_yaw_deg >= 0, source, ": jitter must be >= 0");
  require(substeps >= 1, source, ": substeps must be >= 1");
  std::set<std::string> names{"table", "floor", "robot", "candy"};
  for (const auto& o : objects)
    require(names.insert(o.name).second, source, ": object name '", o.name,
            "' is used twice (table, floor, robot and candy are reserved)");
  for (const auto& g : garments)
    require(names.insert(g.name).second, source, ": garment name '", g.name, "' is used twice");
  for (const auto& g : garments) sim::validate(g.material);
}

SceneDescription default_scene() {
  SceneDescription s;
  SceneObject stand{"stand",
                    "cylinder",
                    {CylinderShape{{0.12, 0.32, 0}, {0.12, 0.32, 0.14}, 0.015}},
                    Texture::solid(Rgb8{90, 70, 50})};
  SceneObject head{
      "head",
      "ellipsoid",
      {EllipsoidShape{{0.12, 0.32, 0.24}, Eigen::Matrix3d::Identity(), {0.075, 0.09, 0.1}}},
      Texture::solid(Rgb8{235, 235, 228})};
  SceneObject rod{"rod",
                  "capsule",
                  {CapsuleShape{{0.25, -0.45, 0.012}, {0.25, -0.15, 0.012}, 0.012}},
                  Texture::solid(Rgb8{150, 150, 160})};
  SceneObject bask{"basket", "basket", basket({0.2, -0.32, 0.04}, {0.16, 0.12, 0.08}, 0.006, 0),
                   Texture::solid(Rgb8{170, 120, 60})};
  s.objects = {stand, head, rod, bask};
  s.candy.count = 8;
  s.candy.center = Eigen::Vector3d(0.2, -0.32, 0.12);
  s.candy.half_size = Eigen::Vector3d(0.04, 0.025, 0.03);
  GarmentPlacement cap;
  cap.name = "cap";
  cap.kind = GarmentKind::KnitCap;
  cap.options.spacing = 0.01;
  cap.material = knit_material();
  cap.position = Eigen::Vector2d(-0.05, 0.0);
  cap.yaw_deg = 90;        // the rim faces the camera
  cap.drop_height = 0.06;  // dropped onto the table, then picked up
  s.garments = {cap};
  return s;
}

SceneDescription parse_scene(const std::string& text, const std::string& source,
                             const std::filesystem::path& base_dir) {
  const json j = io::strict::parse_json(text, source);
  check_keys(j, {"table", "kinect", "robot", "objects", "candy", "garments", "jitter", "substeps"},
             source);
  SceneDescription s;
  s.source = source;
  if (j.contains("table")) {
    const json& t = j.at("table");
    const std::string w = source + ": table";
    check_keys(t, {"half_size", "texture"}, w);
    if (t.contains("half_size")) s.table_half_size = vec2(t, "half_size", w);
    if (t.contains("texture")) s.table_texture = texture(t.at("texture"), s.table_texture, w);
  }
  if (j.contains("kinect")) {
    const json& k = j.at("kinect");
    const std::string w = source + ": kinect";
    check_keys(k, {"target", "distance", "elevation_deg", "azimuth_deg", "noise", "shadow"}, w);
    if (k.contains("target")) s.kinect_target = get_vec3(k, "target", w);
    s.kinect_distance = number_or(k, "distance", s.kinect_distance, w);
    s.kinect_elevation_deg = number_or(k, "elevation_deg", s.kinect_elevation_deg, w);
    s.kinect_azimuth_deg = number_or(k, "azimuth_deg", s.kinect_azimuth_deg, w);
    for (const char* flag : {"noise", "shadow"}) {
      if (!k.contains(flag)) continue;
      require(k.at(flag).is_boolean(), w, ": '", flag, "' must be true or false");
      (std::string(flag) == "noise" ? s.kinect.noise.enabled : s.kinect.noise.shadow) =
          k.at(flag).get<bool>();
    }
  }
  if (j.contains("robot")) {
    const json& r = j.at("robot");
    const std::string w = source + ": robot";
    if (r.is_boolean()) {
      s.robot = r.get<bool>();
    } else {
      check_keys(r,
                 {"urdf", "base", "yaw_deg", "joints", "grip_force", "grasp_reach",
                  "grasp_touched_layer", "finger_span", "cloth_contact"},
                 w);
      if (r.contains("urdf")) s.urdf = resolve_scene_path(get_string(r, "urdf", w), base_dir);
      if (r.contains("base") || r.contains("yaw_deg")) {
        Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
        X.linear() = yaw(number_or(r, "yaw_deg", 0, w));
        X.translation() = r.contains("base") ? get_vec3(r, "base", w) : s.robot_base.translation();
        s.robot_base = X;
      }
      if (r.contains("joints")) {
        const json& q = r.at("joints");
        require(q.is_object(), w, ": 'joints' must be an object of joint name: radians");
        for (const auto& [k, v] : q.items()) {
          require(v.is_number() && std::isfinite(v.get<double>()), w, ": joint '", k,
                  "' must be a finite number");
          s.robot_joints[k] = v.get<double>();
        }
      }
      s.grip_force = number_or(r, "grip_force", s.grip_force, w);
      s.grasp_reach = number_or(r, "grasp_reach", s.grasp_reach, w);
      s.finger_span = number_or(r, "finger_span", s.finger_span, w);
      if (r.contains("cloth_contact")) s.cloth_contact = get_string(r, "cloth_contact", w);
      if (r.contains("grasp_touched_layer")) {
        require(r.at("grasp_touched_layer").is_boolean(), w,
                ": 'grasp_touched_layer' must be true or false");
        s.grasp_touched_layer = r.at("grasp_touched_layer").get<bool>();
      }
    }
  }
  if (j.contains("objects")) {
    const json& a = j.at("objects");
    require(a.is_array(), source, ": 'objects' must be an array");
    for (std::size_t i = 0; i < a.size(); ++i)
      s.objects.push_back(parse_object(a[i], to_message(source, ": objects[", i, "]"), base_dir));
  }
  if (j.contains("candy")) {
    const json& c = j.at("candy");
    const std::string w = source + ": candy";
    check_keys(c, {"count", "radius", "center", "half_size", "texture"}, w);
    s.candy.count = c.contains("count") ? io::strict::get_int(c, "count", w) : 0;
    s.candy.radius = number_or(c, "radius", s.candy.radius, w);
    if (c.contains("center")) s.candy.center = get_vec3(c, "center", w);
    if (c.contains("half_size")) s.candy.half_size = get_vec3(c, "half_size", w);
    if (c.contains("texture")) s.candy.texture = texture(c.at("texture"), s.candy.texture, w);
  }
  if (j.contains("garments")) {
    const json& a = j.at("garments");
    require(a.is_array(), source, ": 'garments' must be an array");
    for (std::size_t i = 0; i < a.size(); ++i)
      s.garments.push_back(parse_garment(a[i], to_message(source, ": garments[", i, "]")));
  }
  if (j.contains("jitter")) {
    const json& jt = j.at("jitter");
    check_keys(jt, {"position", "yaw_deg"}, source + ": jitter");
    s.jitter_position = number_or(jt, "position", 0, source + ": jitter");
    s.jitter_yaw_deg = number_or(jt, "yaw_deg", 0, source + ": jitter");
  }
  if (j.contains("substeps")) s.substeps = io::strict::get_int(j, "substeps", source);
  s.validate();
  return s;
}

SceneDescription read_scene(const std::filesystem::path& path) {
  return parse_scene(io::strict::read_text_file(path, "scene file"), path.string(),
                     path.parent_path());
}

}  // namespace hemline::sim
