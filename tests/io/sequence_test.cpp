#include "hemline/io/sequence.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "hemline/sim/synthetic.hpp"
#include "test_util.hpp"

namespace hemline::io {

TEST(Sequence, WriteReadResume) {
  const auto dir = test::temp_dir("seq") / "rec";
  const Camera cam = sim::SyntheticScene::default_camera();
  std::vector<Frame> frames;
  for (int i = 0; i < 3; ++i)
    frames.push_back(sim::SyntheticScene::tabletop(i).render_frame(cam, 0.1 * i));
  {
    SequenceWriter w(dir, cam);
    w.append(frames[0], R"({"joints": [0.1, 0.2]})");
    w.append(frames[1]);
  }
  {
    SequenceReader r(dir);
    EXPECT_EQ(r.size(), 2u);
    EXPECT_EQ(r.entry(0).meta_json, R"({"joints":[0.1,0.2]})");
  }
  EXPECT_INVALID(SequenceWriter(dir, cam), "already holds a sequence");
  {
    SequenceWriter w(dir, cam, /*resume=*/true);
    w.append(frames[2]);
    EXPECT_INVALID(w.append(frames[0]), "before the previous frame");
  }
  SequenceReader r(dir);
  ASSERT_EQ(r.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    const Frame f = r.frame(i);
    EXPECT_EQ(f.cloud, frames[i].cloud);
    EXPECT_EQ(f.color, frames[i].color);
    EXPECT_DOUBLE_EQ(f.time_s, frames[i].time_s);
    for (std::size_t k = 0; k < f.depth.size(); ++k) {
      const float a = f.depth.pixels()[k], b = frames[i].depth.pixels()[k];
      if (std::isnan(b))
        ASSERT_TRUE(std::isnan(a));
      else
        ASSERT_NEAR(a, b, 0.5e-4 + 1e-6);  // 0.1 mm depth PNG units
    }
  }
  EXPECT_INVALID(r.frame(3), "out of range");
  std::filesystem::remove_all(dir.parent_path());
}

TEST(Sequence, MalformedIndexIsRejected) {
  const auto dir = test::temp_dir("seq");
  EXPECT_INVALID(SequenceReader{dir}, "no sequence.json");
  std::ofstream(dir / "sequence.json")
      << R"({"format":"hemline-sequence","version":1,"frames":[]})";
  EXPECT_INVALID(SequenceReader{dir}, "missing key 'camera'");
  std::ofstream(dir / "sequence.json")
      << R"({"format":"hemline-sequence","version":1,"camera":{"width":640,"height":480,"fx":525,"fy":525,"cx":319.5,"cy":239.5},
            "frames":[{"time_s":0,"cloud":"000000.pcd","extra":1}]})";
  EXPECT_INVALID(SequenceReader{dir}, "unknown key 'extra'");
  std::ofstream(dir / "sequence.json")
      << R"({"format":"hemline-sequence","version":1,"camera":{"width":640,"height":480,"fx":525,"fy":525,"cx":319.5,"cy":239.5},
            "frames":[{"time_s":0,"cloud":"000000.pcd"}]})";
  EXPECT_INVALID(SequenceReader{dir}, "listed file '000000.pcd' is missing");
  std::filesystem::remove_all(dir);
}

}  // namespace hemline::io
