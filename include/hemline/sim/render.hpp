// A triangle rasteriser for the virtual Kinect: visibility (z-buffer, perspective-correct), then an
// exact ray–triangle intersection per covered pixel for depth, normal, barycentric coordinates,
// colour and ground-truth labels. Triangles crossing the near plane are clipped; all triangles are
// two-sided (garments are thin sheets). The image is split into horizontal bands, one per thread.
//
// Units: metres; world frame z up. Colours are albedo × a head-light Lambert term.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "hemline/core/camera.hpp"
#include "hemline/core/image.hpp"
#include "hemline/core/mesh.hpp"
#include "hemline/sim/colliders.hpp"

namespace hemline::sim {

/// Surface colour as a function of a texture coordinate (a 3-D point: the rest position of a
/// cloth particle, the world position of the table, …), so that prints move with the cloth.
enum class TextureKind { Solid, Patches, Stripes };
/// "solid", "patches", "stripes". @throws InvalidArgument naming the allowed kinds.
TextureKind texture_kind(const std::string& name);
const char* to_string(TextureKind k);

struct Texture {
  TextureKind kind = TextureKind::Solid;
  Rgb8 color{128, 128, 128};                        ///< solid colour; first stripe colour
  Rgb8 color2{240, 240, 240};                       ///< second stripe colour
  double scale = 0.05;                              ///< patch cell size / stripe period (m)
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  ///< stripes vary along this direction
  /// Patch colours (empty: a fixed multicoloured palette); each cell of the 3-D grid of size
  /// `scale` takes one, chosen by a hash of the cell and `seed`.
  std::vector<Rgb8> palette;
  std::uint32_t seed = 0;
  /// @throws InvalidArgument (naming `who`) for scale ≤ 0 or non-finite, or a zero axis.
  void validate(const std::string& who) const;
  static Texture solid(Rgb8 c) {
    Texture t;
    t.color = c;
    return t;
  }
  static Texture stripes(Rgb8 a, Rgb8 b, double period, const Eigen::Vector3d& along) {
    Texture t;
    t.kind = TextureKind::Stripes;
    t.color = a;
    t.color2 = b;
    t.scale = period;
    t.axis = along;
    return t;
  }
  static Texture patches(double cell) {
    Texture t;
    t.kind = TextureKind::Patches;
    t.scale = cell;
    return t;
  }
};
Rgb8 texture_color(const Texture& texture, const Eigen::Vector3d& tex_coord);

/// One renderable object. Vertices in the world frame.
struct RenderMesh {
  std::string name;
  std::uint32_t object_id = 1;  ///< ground-truth object id (0 = nothing)
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Eigen::Vector3f> tex_coords;  ///< per vertex, or empty (= vertices)
  std::vector<std::uint32_t> element_ids;   ///< per vertex (garment particle + 1), or empty (0)
  std::vector<std::uint32_t> part_ids;      ///< per vertex (opening index + 1), or empty (0)
  Texture texture;
  /// +1 / −1: the triangles form closed surfaces wound counter-clockwise / clockwise seen from
  /// outside (closed_orientation()); 0: an open or two-sided surface (cloth). Seen from outside —
  /// the mesh wholly beyond the camera's near plane — a closed surface shows only the triangles
  /// facing the camera, and the renderer skips the others (back-face culling; the image is the
  /// same). render_mesh() sets it; code that moves the vertices other than rigidly must keep it
  /// true or set 0.
  int closed = 0;
  /// @throws InvalidArgument (naming `who` and the mesh) on non-finite vertices, indices out of
  /// range, channel sizes ≠ vertex count, object_id 0, `closed` ∉ {−1, 0, 1} or an invalid
  /// texture.
  void validate(const std::string& who) const;
};

/// +1 when `triangles` form closed surfaces (each edge used once in each direction) that all
/// enclose a positive signed volume (counter-clockwise seen from outside), −1 when they all
/// enclose a negative one, 0 otherwise (open or inconsistently wound surfaces, components that
/// disagree, no triangles). O(n log n) in the triangles.
int closed_orientation(const std::vector<Eigen::Vector3f>& vertices,
                       const std::vector<Eigen::Vector3i>& triangles);

/// A mesh as a RenderMesh (vertex positions as float, no channels, `closed` from the mesh).
RenderMesh render_mesh(const TriangleMesh& mesh, std::string name, std::uint32_t object_id,
                       const Texture& texture = {});

/// A triangulation of a collision shape for rendering: spheres, ellipsoids and capsules with
/// `segments` slices (and about segments/2 rings), cylinders with `segments` sides and caps, boxes
/// with 12 triangles, planes as a square of half size `plane_half_size` centred at the point of the
/// plane nearest to the origin; mesh shapes as their mesh.
/// @throws InvalidArgument for an invalid shape, segments < 4 or plane_half_size ≤ 0.
TriangleMesh shape_mesh(const Shape& shape, int segments = 24, double plane_half_size = 2.0);

struct RenderScene {
  std::vector<RenderMesh> meshes;
  std::size_t triangle_count() const;
  /// Validates every mesh; object ids need not be unique (an object may have several meshes).
  void validate(const std::string& who) const;
};

/// What a camera sees at each pixel (all images have the camera's size).
struct RenderResult {
  DepthImage depth;               ///< exact depth along the optical axis (m), NaN = nothing
  Image<Eigen::Vector3f> normal;  ///< unit surface normal (camera frame) facing the camera
  Image<float> incidence;  ///< cos of the angle between the normal and the viewing ray (0 = none)
  ColorImage color;        ///< shaded albedo (black where nothing is seen)
  LabelImage object_id;    ///< RenderMesh::object_id, 0 = nothing
  LabelImage element_id;   ///< element id of the nearest triangle corner, 0 = none
  LabelImage part_id;      ///< part id of the nearest triangle corner, 0 = none
};

/// Which optional channels of a RenderResult a render fills (the others always).
struct RenderChannels {
  bool normal = true;  ///< false: RenderResult::normal is left empty (0 × 0)
};

/// Renders `scene` seen by `camera`. `threads` ≤ 0: all hardware threads.
/// @throws InvalidArgument for an invalid scene.
RenderResult render(const RenderScene& scene, const Camera& camera, int threads = 0,
                    RenderChannels channels = {});
/// The same into `out`, reusing its memory when the sizes match (a frame loop allocates nothing).
void render(const RenderScene& scene, const Camera& camera, RenderResult& out, int threads = 0,
            RenderChannels channels = {});
/// Depth only (no shading pass): the z-buffer's depth, perspective-correct, for shadow maps.
DepthImage render_depth(const RenderScene& scene, const Camera& camera, int threads = 0);
void render_depth(const RenderScene& scene, const Camera& camera, DepthImage& out, int threads = 0);

}  // namespace hemline::sim
