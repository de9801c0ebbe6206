#include <charconv>
#include <iostream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/camera_json.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/io/rgbd.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;

namespace {

std::string ext_of(const fs::path& p) {
  std::string e = p.extension().string();
  for (auto& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

double parse_depth_scale(const std::string& s) {
  if (s == "mm") return io::kDepthScaleMillimetre;
  if (s == "tum") return io::kDepthScaleTum;
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  require(r.ec == std::errc() && r.ptr == s.data() + s.size() && v > 0 && std::isfinite(v),
          "--depth-scale '", s, "' must be mm, tum or metres per unit (> 0)");
  return v;
}

}  // namespace

void add_convert(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "convert",
      "Convert clouds (PCD <-> PLY), meshes (OBJ <-> PLY) and depth PNG + camera JSON to a cloud");
  struct Opts {
    std::string in, out, encoding, camera, depth_scale = "mm", color;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("IN", o->in, "Input: .pcd, .ply, .obj or a 16-bit depth .png")->required();
  cmd->add_option("OUT", o->out, "Output: .pcd, .ply or .obj")->required();
  cmd->add_option(
      "--encoding", o->encoding,
      "PCD: ascii | binary | binary_compressed (default); PLY: ascii | binary (default)");
  cmd->add_option("--camera", o->camera, "Camera JSON for a depth PNG input");
  cmd->add_option("--depth-scale", o->depth_scale,
                  "Depth PNG units: mm (default), tum (1/5000 m) or metres per unit");
  cmd->add_option("--color", o->color, "Colour image registered to the depth PNG");
  cmd->callback([o] {
    const fs::path in = o->in, out = o->out;
    const std::string ie = ext_of(in), oe = ext_of(out);
    require(oe == ".pcd" || oe == ".ply" || oe == ".obj", out.string(), ": output type '", oe,
            "' is unknown; use .pcd, .ply or .obj");
    OrganizedCloud cloud;
    TriangleMesh mesh;
    bool is_mesh = false;
    std::array<double, 7> viewpoint = io::kIdentityViewpoint;
    if (ie == ".pcd") {
      io::PcdFile f = io::read_pcd_file(in);
      cloud = std::move(f.cloud);
      viewpoint = f.header.viewpoint;
    } else if (ie == ".ply") {
      io::PlyFile f = io::read_ply(in);
      is_mesh = !f.mesh.triangles.empty();
      cloud = std::move(f.cloud);
      mesh = std::move(f.mesh);
    } else if (ie == ".obj") {
      mesh = io::read_obj(in);
      is_mesh = true;
    } else if (ie == ".png") {
      require(!o->camera.empty(), in.string(), ": a depth PNG needs --camera CAMERA.json");
      const Camera cam = io::read_camera_json(o->camera);
      cloud = io::read_rgbd_frame(in, cam, parse_depth_scale(o->depth_scale), o->color).cloud;
    } else {
      fail(in.string(), ": input type '", ie, "' is unknown; use .pcd, .ply, .obj or .png");
    }
    if (oe == ".obj") {
      require(is_mesh, out.string(), ": OBJ output needs a mesh input (.obj or a PLY with faces)");
      io::write_obj(out, mesh);
    } else if (oe == ".ply") {
      const auto enc = o->encoding.empty() ? io::PlyEncoding::kBinaryLittleEndian
                                           : io::parse_ply_encoding(o->encoding);
      if (is_mesh)
        io::write_ply(out, mesh, enc);
      else
        io::write_ply(out, cloud, enc);
      if (viewpoint != io::kIdentityViewpoint)
        std::cerr << "hemline: note: " << in.string()
                  << "'s VIEWPOINT is not kept (PLY has no viewpoint)\n";
    } else {
      require(!is_mesh, out.string(), ": PCD holds clouds; a mesh converts to .ply or .obj");
      const auto enc = o->encoding.empty() ? io::PcdEncoding::kBinaryCompressed
                                           : io::parse_pcd_encoding(o->encoding);
      io::write_pcd(out, cloud, enc, viewpoint);
    }
    std::cout << "wrote " << out.string() << "\n";
  });
}

}  // namespace hemline::cli
