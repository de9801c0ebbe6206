#include "hemline/sim/render.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <variant>

#include "fast_math.hpp"
#include "hemline/core/error.hpp"

namespace hemline::sim {
namespace {

using Vec3f = Eigen::Vector3f;
constexpr double kNear = 0.02;  // near clipping plane (m)
constexpr std::uint64_t kNoHit = ~std::uint64_t{0};

std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352dU;
  x ^= x >> 15;
  x *= 0x846ca68bU;
  x ^= x >> 16;
  return x;
}

const std::vector<Rgb8>& default_palette() {
  static const std::vector<Rgb8> p{{200, 30, 40},  {30, 140, 60},  {40, 70, 190},  {230, 200, 40},
                                   {235, 120, 30}, {130, 50, 150}, {40, 180, 190}, {235, 235, 225}};
  return p;
}

int resolve_threads(int threads) {
  return threads > 0 ? threads : std::max(1, omp_get_max_threads());
}

// The z-buffer of one render: largest inverse depth (nearest surface) and (mesh << 32 | triangle)
// per pixel.
struct ZBuffer {
  int width = 0, height = 0;
  std::vector<float> z;
  std::vector<std::uint64_t> id;
};

struct Raster {
  double fx, fy, cx, cy;
  int width, row0, row1;  // rows [row0, row1)
};

// Rasterises one camera-space triangle (all z ≥ near) into rows [row0, row1), unless `cull`
// (RenderMesh::closed, or 0) says it faces away from the camera. With fx, fy > 0 the image-space
// area has the sign of det[p0 p1 p2] = n · p0, negative for a triangle whose counter-clockwise
// side faces the camera.
void raster_triangle(const std::array<Eigen::Vector3d, 3>& p, const Raster& r, ZBuffer& zb,
                     std::uint64_t id, int cull) {
  double sx[3], sy[3], w[3];
  for (int i = 0; i < 3; ++i) {
    w[i] = 1.0 / p[i].z();
    sx[i] = r.fx * p[i].x() * w[i] + r.cx;
    sy[i] = r.fy * p[i].y() * w[i] + r.cy;
  }
  const double area = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sy[1] - sy[0]) * (sx[2] - sx[0]);
  if (!(std::abs(area) > 1e-12) || cull * area > 0) return;
  // Clamp in floating point first (vertices near the near plane project far outside).
  const double xmin = std::clamp(std::min({sx[0], sx[1], sx[2]}), -1.0, r.width + 1.0);
  const double xmax = std::clamp(std::max({sx[0], sx[1], sx[2]}), -1.0, r.width + 1.0);
  const double ymin = std::clamp(std::min({sy[0], sy[1], sy[2]}), -1.0, r.row1 + 1.0);
  const double ymax = std::clamp(std::max({sy[0], sy[1], sy[2]}), -1.0, r.row1 + 1.0);
  const int u0 = std::max(0, -detail::floor_to_int(-xmin));
  const int u1 = std::min(r.width - 1, detail::floor_to_int(xmax));
  const int v0 = std::max(r.row0, -detail::floor_to_int(-ymin));
  const int v1 = std::min(r.row1 - 1, detail::floor_to_int(ymax));
  if (u0 > u1 || v0 > v1) return;
  const double inv_area = 1.0 / area;
  // λ_i(u, v) = a_i u + b_i v + c_i (edge functions of the opposite edges, normalised).
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    a[i] = -(sy[k] - sy[j]) * inv_area;
    b[i] = (sx[k] - sx[j]) * inv_area;
    c[i] = ((sx[k] - sx[j]) * (-sy[j]) - (sy[k] - sy[j]) * (-sx[j])) * inv_area;
  }
  // Inverse depth is affine in screen space: iz(u, v) = Σ λ_i w_i.
  const double ia = a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
  const double ib = b[0] * w[0] + b[1] * w[1] + b[2] * w[2];
  const double ic = c[0] * w[0] + c[1] * w[1] + c[2] * w[2];
  constexpr double eps = 1e-9;
  for (int v = v0; v <= v1; ++v) {
    // The span of this row where all λ_i ≥ −eps, solved per edge (no per-pixel inside test).
    double lo = u0, hi = u1;
    for (int i = 0; i < 3; ++i) {
      const double li = b[i] * v + c[i] + eps;  // λ_i at u = 0, relaxed
      if (a[i] > 0) {
        lo = std::max(lo, -li / a[i]);
      } else if (a[i] < 0) {
        hi = std::min(hi, -li / a[i]);
      } else if (li < 0) {
        hi = -1;
      }
    }
    if (lo > hi) continue;
    const int ua = std::max(u0, -detail::floor_to_int(-lo)),
              ub = std::min(u1, detail::floor_to_int(hi));
    float* zrow = zb.z.data() + static_cast<std::size_t>(v) * zb.width;
    std::uint64_t* idrow = zb.id.data() + static_cast<std::size_t>(v) * zb.width;
    const double row = ib * v + ic;
    for (int u = ua; u <= ub; ++u) {
      const float iz = static_cast<float>(ia * u + row);
      if (iz > zrow[u]) {
        zrow[u] = iz;
        idrow[u] = id;
      }
    }
  }
}

// Clips a camera-space triangle against z = near and rasterises the pieces.
void clip_and_raster(const std::array<Eigen::Vector3d, 3>& p, const Raster& r, ZBuffer& zb,
                     std::uint64_t id, int cull) {
  const int inside = (p[0].z() >= kNear) + (p[1].z() >= kNear) + (p[2].z() >= kNear);
  if (inside == 3) {
    raster_triangle(p, r, zb, id, cull);
    return;
  }
  if (inside == 0) return;
  std::array<Eigen::Vector3d, 4> poly;
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& a = p[i];
    const Eigen::Vector3d& b = p[(i + 1) % 3];
    const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
    if (ia) poly[n++] = a;
    if (ia != ib) poly[n++] = a + (b - a) * ((kNear - a.z()) / (b.z() - a.z()));
  }
  for (int k = 1; k + 1 < n; ++k) raster_triangle({poly[0], poly[k], poly[k + 1]}, r, zb, id, cull);
}

// Camera-space vertices of every mesh.
std::vector<std::vector<Vec3f>> to_camera(const RenderScene& scene, const Camera& camera) {
  const Eigen::Isometry3f X = camera.X_world_camera().isometry().inverse().cast<float>();
  std::vector<std::vector<Vec3f>> out(scene.meshes.size());
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const auto& vin = scene.meshes[m].vertices;
    auto& vout = out[m];
    vout.resize(vin.size());
    for (std::size_t i = 0; i < vin.size(); ++i) vout[i] = X * vin[i];
  }
  return out;
}

template <class T>
void resize(Image<T>& im, int w, int h, const T& fill) {
  if (im.width() != w || im.height() != h) im = Image<T>(w, h, fill);
}

// The z-buffer is per-thread scratch, reused from frame to frame (no page faults in a frame loop).
const ZBuffer& zbuffer(const RenderScene& scene, const std::vector<std::vector<Vec3f>>& cam,
                       const Camera& camera, int threads) {
  const Intrinsics& K = camera.intrinsics();
  thread_local ZBuffer scratch;
  ZBuffer& zb = scratch;  // a plain reference: the worker threads must share the caller's buffer
  zb.width = K.width;
  zb.height = K.height;
  const std::size_t n = static_cast<std::size_t>(K.width) * K.height;
  // Sized here, cleared by each band just before it rasterises its rows (in parallel, and the
  // rows are then in cache).
  zb.z.resize(n);
  zb.id.resize(n);
  // Each triangle's normalised image-row range, once (NaN range = touches the near plane, so
  // every band clips it); bands of rows are then rasterised in parallel, several per thread so
  // that bands with more geometry do not leave a thread idle.
  const int nthreads = resolve_threads(threads);
  thread_local std::vector<std::vector<std::array<float, 2>>> yrange_scratch;
  auto& yrange = yrange_scratch;
  yrange.resize(scene.meshes.size());
  // Back-face culling per mesh: only for closed meshes seen from outside, here wholly beyond the
  // near plane (so neither containing the camera nor cut open by the clipping).
  thread_local std::vector<int> cull_scratch;
  auto& cull = cull_scratch;
  cull.assign(scene.meshes.size(), 0);
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const auto& v = cam[m];
    const auto& tris = scene.meshes[m].triangles;
    if (scene.meshes[m].closed != 0 &&
        std::all_of(v.begin(), v.end(), [](const Vec3f& x) { return x.z() > kNear; }))
      cull[m] = scene.meshes[m].closed;
    auto& yr = yrange[m];
    yr.resize(tris.size());
#pragma omp parallel for schedule(static) num_threads(nthreads) if (tris.size() > 4096)
    for (std::size_t t = 0; t < tris.size(); ++t) {
      const Vec3f& a = v[tris[t][0]];
      const Vec3f& b = v[tris[t][1]];
      const Vec3f& c = v[tris[t][2]];
      if (a.z() > kNear && b.z() > kNear && c.z() > kNear) {
        const float ya = a.y() / a.z(), yb = b.y() / b.z(), yc = c.y() / c.z();
        yr[t] = {std::min({ya, yb, yc}), std::max({ya, yb, yc})};
      } else {
        yr[t] = {-std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity()};
      }
    }
  }
  const int bands = nthreads == 1 ? 1 : std::min(K.height, 4 * nthreads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (int band = 0; band < bands; ++band) {
    const Raster r{
        K.fx, K.fy, K.cx, K.cy, K.width, band * K.height / bands, (band + 1) * K.height / bands};
    // Rows of this band in normalised image coordinates, for a cheap culling test.
    const float yn0 = static_cast<float>((r.row0 - 1 - K.cy) / K.fy),
                yn1 = static_cast<float>((r.row1 - K.cy) / K.fy);
    const std::size_t first = static_cast<std::size_t>(r.row0) * K.width,
                      last = static_cast<std::size_t>(r.row1) * K.width;
    // Inverse depth; 0 = infinitely far.
    std::fill(zb.z.begin() + first, zb.z.begin() + last, 0.0F);
    std::fill(zb.id.begin() + first, zb.id.begin() + last, kNoHit);
    for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
      const auto& v = cam[m];
      const auto& tris = scene.meshes[m].triangles;
      const auto& yr = yrange[m];
      for (std::size_t t = 0; t < tris.size(); ++t) {
        if (yr[t][1] < yn0 || yr[t][0] > yn1) continue;
        clip_and_raster({v[tris[t][0]].cast<double>(), v[tris[t][1]].cast<double>(),
                         v[tris[t][2]].cast<double>()},
                        r, zb, (static_cast<std::uint64_t>(m) << 32) | t, cull[m]);
      }
    }
  }
  return zb;
}

// A unit sphere as rings × slices (poles single vertices); `rings` odd, so no ring at z = 0.
TriangleMesh uv_sphere(int slices, int rings) {
  TriangleMesh m;
  m.vertices.emplace_back(0, 0, 1);
  for (int r = 1; r < rings; ++r) {
    const double th = M_PI * r / rings;
    for (int s = 0; s < slices; ++s) {
      const double ph = 2 * M_PI * s / slices;
      m.vertices.emplace_back(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                              std::cos(th));
    }
  }
  m.vertices.emplace_back(0, 0, -1);
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [&](int r, int s) { return 1 + (r - 1) * slices + (s % slices); };
  for (int s = 0; s < slices; ++s) m.triangles.emplace_back(0, ring(1, s), ring(1, s + 1));
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < slices; ++s) {
      m.triangles.emplace_back(ring(r, s), ring(r + 1, s), ring(r + 1, s + 1));
      m.triangles.emplace_back(ring(r, s), ring(r + 1, s + 1), ring(r, s + 1));
    }
  for (int s = 0; s < slices; ++s)
    m.triangles.emplace_back(south, ring(rings - 1, s + 1), ring(rings - 1, s));
  return m;
}

// A frame whose z axis is the unit vector `axis`.
Eigen::Matrix3d frame_along(const Eigen::Vector3d& axis) {
  const Eigen::Vector3d z = axis.normalized();
  const Eigen::Vector3d t =
      std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = t.cross(z).normalized();
  Eigen::Matrix3d R;
  R << x, z.cross(x), z;
  return R;
}

void transform(TriangleMesh& m, const Eigen::Matrix3d& A, const Eigen::Vector3d& t) {
  for (auto& v : m.vertices) v = A * v + t;
}

}  // namespace

TriangleMesh shape_mesh(const Shape& shape, int segments, double plane_half_size) {
  validate(shape);
  require(segments >= 4, "shape_mesh: segments ", segments, " must be >= 4");
  require(std::isfinite(plane_half_size) && plane_half_size > 0, "shape_mesh: plane half size ",
          plane_half_size, " must be > 0");
  const int rings = (segments / 2) | 1;
  return std::visit(
      [&](const auto& s) -> TriangleMesh {
        using T = std::decay_t<decltype(s)>;
        TriangleMesh m;
        if constexpr (std::is_same_v<T, SphereShape>) {
          m = uv_sphere(segments, rings);
          transform(m, Eigen::Matrix3d::Identity() * s.radius, s.center);
        } else if constexpr (std::is_same_v<T, EllipsoidShape>) {
          m = uv_sphere(segments, rings);
          transform(m, s.axes * s.radii.asDiagonal(), s.center);
        } else if constexpr (std::is_same_v<T, CapsuleShape>) {
          m = uv_sphere(segments, rings);
          const double half = 0.5 * (s.b - s.a).norm();
          for (auto& v : m.vertices)
            v = v * s.radius + Eigen::Vector3d(0, 0, v.z() > 0 ? half : -half);
          transform(m, frame_along(s.b - s.a), 0.5 * (s.a + s.b));
        } else if constexpr (std::is_same_v<T, CylinderShape>) {
          const int n = segments;
          for (int k = 0; k < 2; ++k)
            for (int i = 0; i < n; ++i) {
              const double ph = 2 * M_PI * i / n;
              m.vertices.emplace_back(std::cos(ph), std::sin(ph), k);
            }
          m.vertices.emplace_back(0, 0, 0);
          m.vertices.emplace_back(0, 0, 1);
          for (int i = 0; i < n; ++i) {
            const int j = (i + 1) % n;
            m.triangles.emplace_back(i, j, n + j);
            m.triangles.emplace_back(i, n + j, n + i);
            m.triangles.emplace_back(2 * n, j, i);
            m.triangles.emplace_back(2 * n + 1, n + i, n + j);
          }
          const Eigen::Vector3d axis = s.b - s.a;
          Eigen::Matrix3d A = frame_along(axis);
          A.col(0) *= s.radius;
          A.col(1) *= s.radius;
          A.col(2) *= axis.norm();
          transform(m, A, s.a);
        } else if constexpr (std::is_same_v<T, BoxShape>) {
          for (int i = 0; i < 8; ++i)
            m.vertices.emplace_back(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
          const int f[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                               {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
          for (const auto& q : f) {
            m.triangles.emplace_back(q[0], q[1], q[2]);
            m.triangles.emplace_back(q[0], q[2], q[3]);
          }
          transform(m, s.pose.linear() * s.half_extents.asDiagonal(), s.pose.translation());
        } else if constexpr (std::is_same_v<T, PlaneShape>) {
          const Eigen::Matrix3d R = frame_along(s.normal);
          const Eigen::Vector3d c = s.normal.normalized() * (s.offset / s.normal.norm());
          for (int i = 0; i < 4; ++i)
            m.vertices.push_back(c + plane_half_size * ((i & 1 ? 1.0 : -1.0) * R.col(0) +
                                                        (i & 2 ? 1.0 : -1.0) * R.col(1)));
          m.triangles.emplace_back(0, 1, 3);
          m.triangles.emplace_back(0, 3, 2);
        } else {
          m = s.collider->mesh();
        }
        return m;
      },
      shape);
}

TextureKind texture_kind(const std::string& name) {
  if (name == "solid") return TextureKind::Solid;
  if (name == "patches") return TextureKind::Patches;
  if (name == "stripes") return TextureKind::Stripes;
  fail("texture: unknown kind '", name, "' (allowed: solid, patches, stripes)");
}

const char* to_string(TextureKind k) {
  switch (k) {
    case TextureKind::Solid:
      return "solid";
    case TextureKind::Patches:
      return "patches";
    case TextureKind::Stripes:
      return "stripes";
  }
  return "?";
}

void Texture::validate(const std::string& who) const {
  require(std::isfinite(scale) && scale > 0, who, ": texture scale ", scale, " must be > 0");
  require(axis.allFinite() && axis.norm() > 0, who, ": texture axis must be finite and non-zero");
}

// A texture with its per-pixel constants precomputed (axis / scale, 1 / scale, palette).
struct PreparedTexture {
  TextureKind kind;
  Rgb8 color, color2;
  Eigen::Vector3f stripe;  // axis / (|axis| scale)
  float inv_scale;
  const std::vector<Rgb8>* palette;
  std::uint32_t seed_hash;
  explicit PreparedTexture(const Texture& t)
      : kind(t.kind),
        color(t.color),
        color2(t.color2),
        stripe((t.axis / (t.axis.norm() * t.scale)).cast<float>()),
        inv_scale(static_cast<float>(1.0 / t.scale)),
        palette(t.palette.empty() ? &default_palette() : &t.palette),
        seed_hash(hash32(t.seed ^ 0x9e3779b9U)) {}
  Eigen::Vector3i cells(const Eigen::Vector3f& tc) const {
    Eigen::Vector3i c;
    for (int i = 0; i < 3; ++i) {
      const float x = tc[i] * inv_scale;
      c[i] = std::abs(x) < 2e9F ? detail::floor_to_int(x) : 0;
    }
    return c;
  }
  Rgb8 patch(const Eigen::Vector3i& c) const {
    std::uint32_t h = seed_hash;
    for (int i = 0; i < 3; ++i) h = hash32(h ^ static_cast<std::uint32_t>(c[i]));
    return (*palette)[(static_cast<std::uint64_t>(h) * palette->size()) >> 32];
  }
  Rgb8 operator()(const Eigen::Vector3f& tc) const {
    switch (kind) {
      case TextureKind::Solid:
        return color;
      case TextureKind::Stripes: {
        const float s = stripe.dot(tc);
        return std::abs(s) < 2e9F && s - static_cast<float>(detail::floor_to_int(s)) < 0.5F
                   ? color
                   : color2;
      }
      case TextureKind::Patches:
        return patch(cells(tc));
    }
    return color;
  }
};

Rgb8 texture_color(const Texture& t, const Eigen::Vector3d& tc) {
  return PreparedTexture(t)(tc.cast<float>());
}

void RenderMesh::validate(const std::string& who) const {
  const std::string w = who + ": mesh '" + name + "'";
  require(object_id != 0, w, ": object id 0 is reserved for 'nothing'");
  const std::size_t n = vertices.size();
  for (std::size_t i = 0; i < n; ++i)
    require(vertices[i].allFinite(), w, ": vertex ", i, " is not finite");
  for (std::size_t t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      require(triangles[t][k] >= 0 && static_cast<std::size_t>(triangles[t][k]) < n, w,
              ": triangle ", t, " index ", triangles[t][k], " out of range (", n, " vertices)");
  require(tex_coords.empty() || tex_coords.size() == n, w, ": ", tex_coords.size(),
          " texture coordinates for ", n, " vertices");
  require(element_ids.empty() || element_ids.size() == n, w, ": ", element_ids.size(),
          " element ids for ", n, " vertices");
  require(part_ids.empty() || part_ids.size() == n, w, ": ", part_ids.size(), " part ids for ", n,
          " vertices");
  require(closed >= -1 && closed <= 1, w, ": closed ", closed, " must be -1, 0 or 1");
  texture.validate(w);
}

RenderMesh render_mesh(const TriangleMesh& mesh, std::string name, std::uint32_t object_id,
                       const Texture& texture) {
  RenderMesh r;
  r.name = std::move(name);
  r.object_id = object_id;
  r.vertices.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) r.vertices.push_back(v.cast<float>());
  r.triangles = mesh.triangles;
  r.texture = texture;
  r.closed = closed_orientation(r.vertices, r.triangles);
  return r;
}

int closed_orientation(const std::vector<Eigen::Vector3f>& vertices,
                       const std::vector<Eigen::Vector3i>& triangles) {
  if (triangles.empty()) return 0;
  const std::size_t n = vertices.size();
  // Directed edges (from << 32 | to), sorted: a closed, consistently wound surface has each one
  // once and its reverse once.
  std::vector<std::uint64_t> edges;
  edges.reserve(3 * triangles.size());
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      if (a < 0 || b < 0 || static_cast<std::size_t>(a) >= n || static_cast<std::size_t>(b) >= n ||
          a == b)
        return 0;
      edges.push_back(static_cast<std::uint64_t>(a) << 32 | static_cast<std::uint32_t>(b));
    }
  std::sort(edges.begin(), edges.end());
  if (std::adjacent_find(edges.begin(), edges.end()) != edges.end()) return 0;
  for (const std::uint64_t e : edges)
    if (!std::binary_search(edges.begin(), edges.end(), (e << 32) | (e >> 32))) return 0;
  // Components (union–find over the vertices) and the signed volume each one encloses.
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& t : triangles)
    for (int k = 1; k < 3; ++k) parent[root(static_cast<std::size_t>(t[k]))] = root(t[0]);
  std::vector<double> volume(n, 0.0);
  for (const auto& t : triangles) {
    const Eigen::Vector3d a = vertices[t[0]].cast<double>(), b = vertices[t[1]].cast<double>(),
                          c = vertices[t[2]].cast<double>();
    volume[root(t[0])] += a.dot(b.cross(c));
  }
  // Every component's sign must agree; one enclosing no volume (flat) has no orientation.
  int sign = 0;
  for (const auto& t : triangles) {
    const double vol = volume[root(t[0])];
    const int s = vol > 0 ? 1 : vol < 0 ? -1 : 0;
    if (s == 0 || (sign != 0 && s != sign)) return 0;
    sign = s;
  }
  return sign;
}

std::size_t RenderScene::triangle_count() const {
  std::size_t n = 0;
  for (const auto& m : meshes) n += m.triangles.size();
  return n;
}

void RenderScene::validate(const std::string& who) const {
  require(meshes.size() < (std::size_t{1} << 31), who, ": too many meshes");
  for (const auto& m : meshes) m.validate(who);
}

DepthImage render_depth(const RenderScene& scene, const Camera& camera, int threads) {
  DepthImage depth;
  render_depth(scene, camera, depth, threads);
  return depth;
}

void render_depth(const RenderScene& scene, const Camera& camera, DepthImage& depth, int threads) {
  scene.validate("render_depth");
  const ZBuffer& zb = zbuffer(scene, to_camera(scene, camera), camera, threads);
  resize(depth, zb.width, zb.height, 0.0F);
  float* d = depth.data();
  const float nan = std::nanf("");
  const int n = static_cast<int>(zb.z.size());
  // A pixel was written iff its inverse depth is > 0 (the clear value; every surface beyond the
  // near plane has 1/z > 0), so the ids need not be read.
#pragma omp parallel for schedule(static) num_threads(resolve_threads(threads))
  for (int i = 0; i < n; ++i) d[i] = zb.z[i] > 0 ? 1.0F / zb.z[i] : nan;
}

RenderResult render(const RenderScene& scene, const Camera& camera, int threads,
                    RenderChannels channels) {
  RenderResult out;
  render(scene, camera, out, threads, channels);
  return out;
}

void render(const RenderScene& scene, const Camera& camera, RenderResult& out, int threads,
            RenderChannels channels) {
  scene.validate("render");
  const auto cam = to_camera(scene, camera);
  const ZBuffer& zb = zbuffer(scene, cam, camera, threads);
  const Intrinsics& K = camera.intrinsics();
  const int W = K.width, H = K.height;
  // Sized once; every pixel is written below (misses included), so no clearing pass.
  resize(out.depth, W, H, 0.0F);
  if (channels.normal) {
    resize(out.normal, W, H, Eigen::Vector3f(Eigen::Vector3f::Zero()));
  } else {
    out.normal = {};
  }
  Eigen::Vector3f* normal = channels.normal ? out.normal.data() : nullptr;
  resize(out.incidence, W, H, 0.0F);
  resize(out.color, W, H, Rgb8{});
  resize(out.object_id, W, H, 0U);
  resize(out.element_id, W, H, 0U);
  resize(out.part_id, W, H, 0U);
  // Per triangle, once: the unit normal and the dual basis (g1, g2) of its edges in the camera
  // frame, so that a point P of its plane has barycentric coordinates b_k = g_k · (P − p0).
  struct TriFrame {
    Eigen::Vector3f p0, g1, g2, n;
  };
  thread_local std::vector<std::vector<TriFrame>> frames_scratch;
  std::vector<std::vector<TriFrame>>& frames = frames_scratch;
  frames.resize(scene.meshes.size());
  const int nthreads = resolve_threads(threads);
  // In chunks of up to 1024 triangles across all meshes, so that many small meshes (candy)
  // spread over the threads too.
  struct Chunk {
    std::size_t mesh, begin, end;
  };
  thread_local std::vector<Chunk> chunks_scratch;
  std::vector<Chunk>& chunks = chunks_scratch;
  chunks.clear();
  for (std::size_t m = 0; m < scene.meshes.size(); ++m) {
    const std::size_t nt = scene.meshes[m].triangles.size();
    frames[m].resize(nt);
    for (std::size_t t = 0; t < nt; t += 1024) chunks.push_back({m, t, std::min(nt, t + 1024)});
  }
  const int nchunks = static_cast<int>(chunks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(nthreads)
  for (int c = 0; c < nchunks; ++c) {
    const Chunk& ch = chunks[c];
    const auto& tris = scene.meshes[ch.mesh].triangles;
    auto& fr = frames[ch.mesh];
    const auto& cv = cam[ch.mesh];
    for (std::size_t t = ch.begin; t < ch.end; ++t) {
      const Eigen::Vector3d p0 = cv[tris[t][0]].cast<double>();
      const Eigen::Vector3d e1 = cv[tris[t][1]].cast<double>() - p0;
      const Eigen::Vector3d e2 = cv[tris[t][2]].cast<double>() - p0;
      const Eigen::Vector3d n = e1.cross(e2);
      const double nn = n.squaredNorm();
      TriFrame& f = fr[t];
      f.p0 = p0.cast<float>();
      if (nn > 0) {
        f.g1 = (e2.cross(n) / nn).cast<float>();
        f.g2 = (n.cross(e1) / nn).cast<float>();
        f.n = (n / std::sqrt(nn)).cast<float>();
      } else {
        f.g1 = f.g2 = Eigen::Vector3f::Zero();
        f.n = -p0.normalized().cast<float>();
      }
    }
  }
  std::vector<PreparedTexture> textures;
  textures.reserve(scene.meshes.size());
  for (const auto& mesh : scene.meshes) textures.emplace_back(mesh.texture);
  // Each column's normalised image coordinate, once (a division per pixel otherwise).
  thread_local std::vector<float> du_scratch;
  std::vector<float>& du = du_scratch;
  du.resize(W);
  for (int u = 0; u < W; ++u) du[u] = static_cast<float>((u - K.cx) / K.fx);
#pragma omp parallel for schedule(dynamic, 8) num_threads(nthreads)
  for (int v = 0; v < H; ++v) {
    const float dv = static_cast<float>((v - K.cy) / K.fy);
    std::size_t last_mesh = ~std::size_t{0};
    Eigen::Vector3i last_cells = Eigen::Vector3i::Zero();
    Rgb8 last_albedo{};
    for (int u = 0; u < W; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * W + u;
      const std::uint64_t id = zb.id[i];
      if (id == kNoHit) {
        out.depth.data()[i] = std::numeric_limits<float>::quiet_NaN();
        if (normal) normal[i] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        out.color.data()[i] = Rgb8{0, 0, 0};
        out.incidence.data()[i] = 0;
        out.object_id.data()[i] = out.element_id.data()[i] = out.part_id.data()[i] = 0;
        continue;
      }
      const std::size_t m = id >> 32, t = id & 0xffffffffU;
      const RenderMesh& mesh = scene.meshes[m];
      const Eigen::Vector3i& tri = mesh.triangles[t];
      const TriFrame& f = frames[m][t];
      const float z = 1.0F / zb.z[i];  // perspective-correct: exact for a planar triangle
      const Eigen::Vector3f d(du[u], dv, 1.0F);
      const Eigen::Vector3f q = z * d - f.p0;
      const float b1 = std::clamp(f.g1.dot(q), 0.0F, 1.0F);
      const float b2 = std::clamp(f.g2.dot(q), 0.0F, 1.0F - b1);
      const float b0 = 1.0F - b1 - b2;
      const float nd = f.n.dot(d);
      out.depth.data()[i] = z;
      if (normal) normal[i] = nd > 0 ? Eigen::Vector3f(-f.n) : f.n;  // facing the camera
      const auto& tcs = mesh.tex_coords.empty() ? mesh.vertices : mesh.tex_coords;
      const Eigen::Vector3f tc = b0 * tcs[tri[0]] + b1 * tcs[tri[1]] + b2 * tcs[tri[2]];
      // A patch texture's colour is a hash of the cell (three in sequence, the longest chain of
      // the pass); neighbouring pixels mostly share their cell, so the row remembers the last.
      Rgb8 albedo;
      if (textures[m].kind == TextureKind::Patches) {
        const Eigen::Vector3i c = textures[m].cells(tc);
        if (m != last_mesh || c != last_cells) {
          last_mesh = m;
          last_cells = c;
          last_albedo = textures[m].patch(c);
        }
        albedo = last_albedo;
      } else {
        albedo = textures[m](tc);
      }
      const float incidence = std::min(1.0F, std::abs(nd) / d.norm());
      out.incidence.data()[i] = incidence;
      const float shade = 0.3F + 0.7F * incidence;
      out.color.data()[i] = Rgb8{static_cast<std::uint8_t>(albedo.r * shade + 0.5F),
                                 static_cast<std::uint8_t>(albedo.g * shade + 0.5F),
                                 static_cast<std::uint8_t>(albedo.b * shade + 0.5F)};
      out.object_id.data()[i] = mesh.object_id;
      const int corner = b0 >= b1 && b0 >= b2 ? 0 : (b1 >= b2 ? 1 : 2);
      out.element_id.data()[i] = mesh.element_ids.empty() ? 0 : mesh.element_ids[tri[corner]];
      out.part_id.data()[i] = mesh.part_ids.empty() ? 0 : mesh.part_ids[tri[corner]];
    }
  }
}

}  // namespace hemline::sim
