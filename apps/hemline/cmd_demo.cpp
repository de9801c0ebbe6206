// hemline demo: the main job on a built-in default. For now: load a real Kinect scene (or render
// the built-in synthetic tabletop when the shared data is absent), summarize it and write previews.
#include <fstream>
#include <iostream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/sim/synthetic.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;

namespace {

// Depth (z of each organized point) and colour images of an organized cloud.
void cloud_images(const OrganizedCloud& c, DepthImage& depth, ColorImage& color) {
  depth = DepthImage(c.width(), c.height(), std::numeric_limits<float>::quiet_NaN());
  color = ColorImage(c.width(), c.height());
  for (int v = 0; v < c.height(); ++v)
    for (int u = 0; u < c.width(); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width() + u;
      if (c.is_valid(i)) depth(u, v) = c.xyz()[i].z();
      if (c.has_rgb()) color(u, v) = c.rgb()[i];
    }
}

}  // namespace

void add_demo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "Main job on a built-in default: load a real Kinect scene, summarize it, write previews");
  struct Opts {
    std::string data, out = "out", scene;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data,
                  "Shared data directory (default: $HEMLINE_SHARED_DATA or ../shared/data)");
  cmd->add_option("--scene", o->scene, "A PCD file to use instead of the default Kinect scene");
  cmd->add_option("--out", o->out, "Output directory (default: out)");
  cmd->callback([o] {
    const fs::path out = o->out;
    fs::create_directories(out);
    fs::path scene = o->scene;
    if (scene.empty()) {
      const fs::path data = o->data.empty() ? shared_data_dir() : fs::path(o->data);
      const fs::path def = data / "pcl-grabber-sequence" / "frame_20121214T142255.814212.pcd";
      std::error_code ec;
      if (!data.empty() && fs::is_regular_file(def, ec)) scene = def;
    }
    nlohmann::json summary;
    DepthImage depth;
    ColorImage color;
    if (!scene.empty()) {
      std::cout << "demo: real Kinect scene " << scene.string() << "\n";
      summary = summarize_path(scene);
      cloud_images(io::read_pcd(scene), depth, color);
    } else {
      std::cout << "demo: shared data not found (set HEMLINE_SHARED_DATA or --data); "
                   "rendering the built-in synthetic tabletop\n";
      const sim::SyntheticScene s = sim::SyntheticScene::tabletop(0);
      const Frame f = s.render_frame(sim::SyntheticScene::default_camera());
      const fs::path pcd = out / "demo_scene.pcd";
      io::write_pcd(pcd, f.cloud);
      summary = summarize_path(pcd);
      depth = f.depth;
      color = f.color;
    }
    std::cout << summary_text(summary);
    io::write_color_png(out / "demo_depth.png", io::colorize_depth(depth));
    io::write_color_png(out / "demo_color.png", color);
    io::write_file_atomic(out / "demo_summary.json", summary.dump(2) + "\n");
    std::cout << "wrote " << (out / "demo_depth.png").string() << ", "
              << (out / "demo_color.png").string() << ", " << (out / "demo_summary.json").string()
              << "\n";
  });
}

}  // namespace hemline::cli
