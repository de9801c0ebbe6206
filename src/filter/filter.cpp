#include "hemline/filter/filter.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "hemline/core/error.hpp"
#include "hemline/robot/pattern.hpp"

namespace hemline::filter {

using robot::Primitive;
using robot::PrimitiveType;

GroupAssignment assign_groups(const FilterConfig& cfg, std::span<const Primitive> prims) {
  std::vector<robot::DescriptionPattern> res;
  for (const auto& g : cfg.groups) res.emplace_back(g.regex);
  GroupAssignment a;
  a.group_of.assign(prims.size(), -1);
  a.primitives_per_group.assign(cfg.groups.size(), 0);
  for (std::size_t i = 0; i < prims.size(); ++i) {
    prims[i].validate("filter");
    for (std::size_t g = 0; g < res.size(); ++g) {
      if (!res[g].full_match(prims[i].description)) continue;
      require(a.group_of[i] < 0, "filter: primitive '", prims[i].description,
              "' matches both group '", cfg.groups[static_cast<std::size_t>(a.group_of[i])].id,
              "' and group '", cfg.groups[g].id, "'; groups must be disjoint");
      a.group_of[i] = static_cast<int>(g);
    }
    if (a.group_of[i] < 0)
      a.unmatched.push_back(prims[i].description);
    else
      ++a.primitives_per_group[static_cast<std::size_t>(a.group_of[i])];
  }
  return a;
}

namespace {

void check_inputs(const FilterConfig& cfg, const OrganizedCloud& cloud, const DepthImage* depth) {
  cloud.validate("filter");
  require(!cloud.empty(), "filter: the cloud is empty");
  bool uses_depth = false;
  for (const auto& a : cfg.actions)
    uses_depth = uses_depth || a.type == ActionType::kFilterDepthImage;
  if (uses_depth) {
    require(depth != nullptr, "filter: <filterdepthimg> in ", cfg.source,
            " needs the source depth image");
  }
  if (depth != nullptr) {
    require(depth->width() == cloud.width() && depth->height() == cloud.height(),
            "filter: depth image is ", depth->width(), " x ", depth->height(), " but the cloud is ",
            cloud.width(), " x ", cloud.height());
  }
}

// A clause as bit masks.
struct MaskClause {
  std::vector<std::uint64_t> inner, outer;
};
struct CompiledAction {
  const Action* action;
  std::vector<MaskClause> clauses;
};

std::vector<CompiledAction> compile(const FilterConfig& cfg, std::size_t words) {
  std::vector<CompiledAction> out;
  for (const auto& a : cfg.actions) {
    CompiledAction c{&a, {}};
    for (const auto& cl : a.dnf) {
      MaskClause m{std::vector<std::uint64_t>(words, 0), std::vector<std::uint64_t>(words, 0)};
      for (int g : cl.inner) m.inner[static_cast<std::size_t>(g) / 64] |= 1ULL << (g % 64);
      for (int g : cl.outer) m.outer[static_cast<std::size_t>(g) / 64] |= 1ULL << (g % 64);
      c.clauses.push_back(std::move(m));
    }
    out.push_back(std::move(c));
  }
  return out;
}

bool matches(const CompiledAction& a, const std::uint64_t* bits, std::size_t words) {
  for (const auto& c : a.clauses) {
    bool ok = true;
    for (std::size_t w = 0; w < words && ok; ++w)
      ok = (bits[w] & c.inner[w]) == c.inner[w] && (bits[w] & c.outer[w]) == 0;
    if (ok) return true;
  }
  return false;
}

// Applies one action to point i (input index). Returns true if it matched.
void apply_action(const Action& a, OrganizedCloud& c, std::size_t i, DepthImage* depth,
                  std::uint8_t* removed) {
  switch (a.type) {
    case ActionType::kRemove:
      removed[i] = 1;
      break;
    case ActionType::kInvalidate:
      c.invalidate(i);
      break;
    case ActionType::kSetPos:
      c.xyz()[i] = Eigen::Vector3f(static_cast<float>(a.x), static_cast<float>(a.y),
                                   static_cast<float>(a.z));
      break;
    case ActionType::kLabel:
      c.label()[i] = a.label;
      break;
    case ActionType::kColor:
      c.rgb()[i] = Rgb8{a.r, a.g, a.b};
      break;
    case ActionType::kIntensity:
      c.intensity()[i] = a.intensity;
      break;
    case ActionType::kFilterDepthImage:
      depth->pixels()[i] = a.depth_value;
      break;
  }
}

void prepare_channels(const FilterConfig& cfg, OrganizedCloud& c) {
  for (const auto& a : cfg.actions) {
    if (a.type == ActionType::kLabel && !c.has_label()) c.enable_label();
    if (a.type == ActionType::kColor && !c.has_rgb()) c.enable_rgb();
    if (a.type == ActionType::kIntensity && !c.has_intensity()) c.enable_intensity();
  }
}

// Removes the flagged points (order kept); the cloud becomes unorganized if any were removed.
// Blocks of points are counted and copied in parallel into a per-thread spare buffer that is then
// swapped with the channel, so the spare's pages are reused on the next call.
template <class T>
void compact_channel(std::vector<T>& v, const std::uint8_t* removed,
                     const std::vector<std::size_t>& block_begin,
                     const std::vector<std::size_t>& out_begin, std::size_t kept, int threads) {
  if (v.empty()) return;
  thread_local std::vector<T> tl_spare;
  std::vector<T>& spare = tl_spare;
  spare.resize(kept);
  const auto nb = static_cast<long>(block_begin.size()) - 1;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long b = 0; b < nb; ++b) {
    std::size_t j = out_begin[static_cast<std::size_t>(b)];
    for (std::size_t i = block_begin[static_cast<std::size_t>(b)];
         i < block_begin[static_cast<std::size_t>(b) + 1]; ++i)
      if (!removed[i]) spare[j++] = v[i];
  }
  v.swap(spare);
}

void compact_in_place(OrganizedCloud& c, const std::vector<std::uint8_t>& removed,
                      int threads = 1) {
  const std::size_t n = c.size();
  constexpr std::size_t kBlock = 16384;
  std::vector<std::size_t> block_begin, out_begin{0};
  for (std::size_t b = 0; b < n; b += kBlock) block_begin.push_back(b);
  block_begin.push_back(n);
  const std::size_t nb = block_begin.size() - 1;
  std::vector<std::size_t> kept(nb, 0);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long b = 0; b < static_cast<long>(nb); ++b) {
    std::size_t k = 0;
    for (std::size_t i = block_begin[static_cast<std::size_t>(b)];
         i < block_begin[static_cast<std::size_t>(b) + 1]; ++i)
      k += removed[i] ? 0 : 1;
    kept[static_cast<std::size_t>(b)] = k;
  }
  for (std::size_t b = 0; b < nb; ++b) out_begin.push_back(out_begin.back() + kept[b]);
  const std::size_t total = out_begin.back();
  if (total == n) return;
  compact_channel(c.xyz(), removed.data(), block_begin, out_begin, total, threads);
  compact_channel(c.rgb(), removed.data(), block_begin, out_begin, total, threads);
  compact_channel(c.normal(), removed.data(), block_begin, out_begin, total, threads);
  compact_channel(c.label(), removed.data(), block_begin, out_begin, total, threads);
  compact_channel(c.intensity(), removed.data(), block_begin, out_begin, total, threads);
  c.reshape(static_cast<int>(total), total == 0 ? 0 : 1);
}

FilterResult make_result(const FilterConfig& cfg, const GroupAssignment& ga, std::size_t n) {
  FilterResult r;
  for (const auto& a : cfg.actions) r.actions.push_back({to_string(a.type), a.line, 0});
  for (const auto& g : cfg.groups) r.group_ids.push_back(g.id);
  r.points_per_group.assign(cfg.groups.size(), 0);
  r.unmatched_primitives = ga.unmatched;
  r.input_points = n;
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
FilterResult apply_filter_reference(const FilterConfig& cfg, std::span<const Primitive> prims,
                                    OrganizedCloud& cloud, DepthImage* depth) {
  check_inputs(cfg, cloud, depth);
  const GroupAssignment ga = assign_groups(cfg, prims);
  FilterResult res = make_result(cfg, ga, cloud.size());
  prepare_channels(cfg, cloud);
  const std::size_t n = cloud.size(), G = cfg.groups.size();
  // Memberships of every point from the input positions, before any action changes them.
  std::vector<std::uint8_t> inside(n * std::max<std::size_t>(G, 1), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud.xyz()[i].cast<double>();
    for (std::size_t k = 0; k < prims.size(); ++k) {
      const int g = ga.group_of[k];
      if (g < 0) continue;
      if (prims[k].contains(p, cfg.groups[static_cast<std::size_t>(g)].padding_m))
        inside[i * G + static_cast<std::size_t>(g)] = 1;
    }
  }
  std::vector<std::uint8_t> removed(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t g = 0; g < G; ++g) res.points_per_group[g] += inside[i * G + g];
    const auto in = [&](int g) { return inside[i * G + static_cast<std::size_t>(g)] != 0; };
    for (std::size_t a = 0; a < cfg.actions.size(); ++a) {
      if (!cfg.actions[a].formula.eval(in)) continue;
      ++res.actions[a].points;
      apply_action(cfg.actions[a], cloud, i, depth, removed.data());
    }
  }
  compact_in_place(cloud, removed);
  res.output_points = cloud.size();
  res.organized_output = cloud.is_organized();
  return res;
}

// ---------------------------------------------------------------------------------------------
namespace {

struct Tile {
  std::size_t begin = 0;  // unorganized: [begin, end) point range
  std::size_t end = 0;
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;  // organized: pixel rectangle [u0, u1) × [v0, v1)
  Eigen::AlignedBox3d box;             // bounds of the valid points (empty if none)
};

template <class Fn>
void for_points(const Tile& t, const OrganizedCloud& c, Fn&& fn) {
  if (c.is_organized()) {
    for (int v = t.v0; v < t.v1; ++v) {
      const std::size_t row = static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width());
      for (int u = t.u0; u < t.u1; ++u) fn(row + static_cast<std::size_t>(u));
    }
  } else {
    for (std::size_t i = t.begin; i < t.end; ++i) fn(i);
  }
}

enum class Overlap { kOutside, kInside, kPartial };

// Classifies a tile's bounds against a (padded) convex primitive: outside if the tile's box misses
// the primitive's world bounds or — seen in the primitive's frame — its local bounds (the
// separating axes of both frames); inside if all 8 corners are inside (convexity).
Overlap classify(const Eigen::AlignedBox3d& box, const Primitive& p,
                 const Eigen::AlignedBox3d& pbounds, const Eigen::Isometry3d& X_inv, double pad) {
  if (box.isEmpty() || !pbounds.intersects(box)) return Overlap::kOutside;
  int in = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d q = X_inv * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    in += p.contains_local(q, pad) ? 1 : 0;
  }
  if (in == 8) return Overlap::kInside;
  if (p.type == PrimitiveType::kHalfSpace)
    return lo.z() > pad ? Overlap::kOutside : Overlap::kPartial;
  const Eigen::Vector3d h = 0.5 * p.extents + Eigen::Vector3d::Constant(pad);
  if ((lo.array() > h.array()).any() || (hi.array() < -h.array()).any()) return Overlap::kOutside;
  return Overlap::kPartial;
}

}  // namespace

FilterResult apply_filter(const FilterConfig& cfg, std::span<const Primitive> prims,
                          OrganizedCloud& cloud, DepthImage* depth, const FilterOptions& opt) {
  check_inputs(cfg, cloud, depth);
  const GroupAssignment ga = assign_groups(cfg, prims);
  FilterResult res = make_result(cfg, ga, cloud.size());
  prepare_channels(cfg, cloud);
  const std::size_t n = cloud.size(), G = cfg.groups.size();
  const std::size_t words = std::max<std::size_t>(1, (G + 63) / 64);
  const auto actions = compile(cfg, words);
  // With up to 16 groups, every action is a truth table over the membership bits.
  const bool use_lut = G <= 16;
  std::vector<std::vector<std::uint8_t>> luts;
  if (use_lut) {
    for (const auto& a : actions) {
      std::vector<std::uint8_t> t(std::size_t{1} << G);
      for (std::uint64_t m = 0; m < t.size(); ++m) t[m] = matches(a, &m, 1) ? 1 : 0;
      luts.push_back(std::move(t));
    }
  }

  // Primitives of groups, with padding, inverse poses and bounds.
  struct P {
    const Primitive* prim;
    int group;
    double pad;
    Eigen::Isometry3d X_inv;
    Eigen::AlignedBox3d bounds;
  };
  std::vector<P> ps;
  for (std::size_t k = 0; k < prims.size(); ++k) {
    const int g = ga.group_of[k];
    if (g < 0) continue;
    const double pad = cfg.groups[static_cast<std::size_t>(g)].padding_m;
    ps.push_back({&prims[k], g, pad, prims[k].X_world_primitive.inverse(Eigen::Isometry),
                  prims[k].world_bounds(pad)});
  }

  // Coarse tiles (64 × 64 pixels, or 4096 points) holding fine tiles (16 × 16, or 256 points).
  constexpr int kFine = 8, kPerCoarse = 8;
  std::vector<Tile> coarse;
  std::vector<std::vector<Tile>> fine;
  if (cloud.is_organized()) {
    const int W = cloud.width(), H = cloud.height(), C = kFine * kPerCoarse;
    for (int v0 = 0; v0 < H; v0 += C)
      for (int u0 = 0; u0 < W; u0 += C) {
        Tile t;
        t.u0 = u0;
        t.v0 = v0;
        t.u1 = std::min(W, u0 + C);
        t.v1 = std::min(H, v0 + C);
        coarse.push_back(t);
        std::vector<Tile> f;
        for (int fv = t.v0; fv < t.v1; fv += kFine)
          for (int fu = t.u0; fu < t.u1; fu += kFine) {
            Tile s;
            s.u0 = fu;
            s.v0 = fv;
            s.u1 = std::min(t.u1, fu + kFine);
            s.v1 = std::min(t.v1, fv + kFine);
            f.push_back(s);
          }
        fine.push_back(std::move(f));
      }
  } else {
    const std::size_t C = static_cast<std::size_t>(kFine * kFine * kPerCoarse * kPerCoarse),
                      F = kFine * kFine;
    for (std::size_t b = 0; b < n; b += C) {
      Tile t;
      t.begin = b;
      t.end = std::min(n, b + C);
      coarse.push_back(t);
      std::vector<Tile> f;
      for (std::size_t s = t.begin; s < t.end; s += F) {
        Tile x;
        x.begin = s;
        x.end = std::min(t.end, s + F);
        f.push_back(x);
      }
      fine.push_back(std::move(f));
    }
  }

  // Per-calling-thread scratch for the removal flags, reused across calls: filtering a stream of
  // frames then touches no fresh pages (a page fault costs ~2.7 µs on the project's VM).
  // (A reference, because inside the OpenMP region a thread_local's name means the worker's own.)
  thread_local std::vector<std::uint8_t> tl_removed;
  std::vector<std::uint8_t>& removed = tl_removed;
  if (removed.size() < n) removed.resize(n);
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  std::vector<std::vector<std::size_t>> action_counts(static_cast<std::size_t>(threads),
                                                      std::vector<std::size_t>(actions.size(), 0));
  std::vector<std::vector<std::size_t>> group_counts(static_cast<std::size_t>(threads),
                                                     std::vector<std::size_t>(G, 0));
  const bool use_hist = G <= 10;  // then count membership values, 2^G per thread
  std::vector<std::vector<std::size_t>> hists(
      static_cast<std::size_t>(threads),
      std::vector<std::size_t>(use_hist ? std::size_t{1} << G : 0, 0));
  const auto& xyz = cloud.xyz();

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t ci = 0; ci < coarse.size(); ++ci) {
    const int tid = omp_get_thread_num();
    auto& fts = fine[ci];
    // Bounds of the fine tiles' valid points (this pass also brings them into cache).
    Eigen::AlignedBox3d cbox;
    // Validity of each fine tile's (at most 64) points as a bit mask, so later passes need not
    // re-test finiteness.
    std::vector<std::uint64_t> vmask(fts.size(), 0);
    for (std::size_t fi = 0; fi < fts.size(); ++fi) {
      auto& ft = fts[fi];
      float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
      std::uint64_t vm = 0;
      std::size_t kk = 0;
      for_points(ft, cloud, [&](std::size_t i) {
        const float* q = xyz[i].data();
        const std::size_t bit = kk++;
        if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]))) return;
        vm |= 1ULL << bit;
        for (int k = 0; k < 3; ++k) {
          lo[k] = std::min(lo[k], q[k]);
          hi[k] = std::max(hi[k], q[k]);
        }
      });
      vmask[fi] = vm;
      ft.box = lo[0] <= hi[0] ? Eigen::AlignedBox3d(Eigen::Vector3d(lo[0], lo[1], lo[2]),
                                                    Eigen::Vector3d(hi[0], hi[1], hi[2]))
                              : Eigen::AlignedBox3d();
      if (!ft.box.isEmpty()) cbox.extend(ft.box);
    }
    // Primitives that reach this coarse tile, with their coarse classification.
    std::vector<std::pair<const P*, Overlap>> candidates;
    for (const auto& p : ps) {
      const Overlap co = classify(cbox, *p.prim, p.bounds, p.X_inv, p.pad);
      if (co != Overlap::kOutside) candidates.emplace_back(&p, co);
    }
    auto& ac = action_counts[static_cast<std::size_t>(tid)];
    auto& gc = group_counts[static_cast<std::size_t>(tid)];
    auto& hist = hists[static_cast<std::size_t>(tid)];
    // Per fine tile: memberships in a small scratch (tile mask for primitives containing the whole
    // tile, point tests where a primitive's boundary crosses it), then the actions in document
    // order.
    std::vector<std::uint64_t> local(static_cast<std::size_t>(kFine * kFine) * words);
    std::vector<std::uint64_t> tm(words);
    const bool lone_remove =
        use_hist && actions.size() == 1 && actions[0].action->type == ActionType::kRemove;
    const std::uint8_t* lut0 = use_lut ? luts[0].data() : nullptr;
    for (std::size_t fi = 0; fi < fts.size(); ++fi) {
      const auto& ft = fts[fi];
      const std::uint64_t vm = vmask[fi];
      std::fill(local.begin(), local.end(), 0);
      std::fill(tm.begin(), tm.end(), 0);
      for (const auto& candidate : candidates) {
        const auto& p = candidate.first;  // (not a structured binding: the lambda below uses it)
        const Overlap co = candidate.second;
        const Overlap fo = co == Overlap::kInside
                               ? Overlap::kInside
                               : classify(ft.box, *p->prim, p->bounds, p->X_inv, p->pad);
        if (fo == Overlap::kOutside) continue;
        const std::uint64_t bit = 1ULL << (p->group % 64);
        const std::size_t word = static_cast<std::size_t>(p->group) / 64;
        if (fo == Overlap::kInside) {
          tm[word] |= bit;
          continue;
        }
        std::size_t k = 0;
        for_points(ft, cloud, [&](std::size_t i) {
          if (((vm >> k) & 1ULL) &&
              p->prim->contains_local(p->X_inv * xyz[i].cast<double>(), p->pad))
            local[k * words + word] |= bit;
          ++k;
        });
      }
      std::size_t k = 0;
      if (lone_remove) {  // the common case (Listing 4.1): one <remove>, few groups
        const std::uint64_t t0 = tm[0];
        for_points(ft, cloud, [&](std::size_t i) {
          const std::uint64_t m = local[k] | (((vm >> k) & 1ULL) ? t0 : 0);
          ++k;
          ++hist[m];
          removed[i] = lut0[m];
        });
        continue;
      }
      for_points(ft, cloud, [&](std::size_t i) {
        std::uint64_t* b = local.data() + k * words;
        if ((vm >> k) & 1ULL)
          for (std::size_t w = 0; w < words; ++w) b[w] |= tm[w];
        ++k;
        removed[i] = 0;
        if (use_hist) {
          ++hist[b[0]];
        } else {
          for (std::size_t w = 0; w < words; ++w)
            for (std::uint64_t x = b[w]; x != 0; x &= x - 1)
              ++gc[w * 64 + static_cast<std::size_t>(std::countr_zero(x))];
        }
        for (std::size_t a = 0; a < actions.size(); ++a) {
          const bool hit = use_lut ? luts[a][b[0]] != 0 : matches(actions[a], b, words);
          if (!hit) continue;
          if (!use_hist) ++ac[a];
          apply_action(*actions[a].action, cloud, i, depth, removed.data());
        }
      });
    }
  }
  // Counts from the membership histograms (few groups) or the per-point tallies.
  if (use_hist) {
    for (int t = 0; t < threads; ++t) {
      const auto& h = hists[static_cast<std::size_t>(t)];
      for (std::size_t m = 0; m < h.size(); ++m) {
        if (h[m] == 0) continue;
        for (std::size_t g = 0; g < G; ++g)
          if ((m >> g) & 1) group_counts[static_cast<std::size_t>(t)][g] += h[m];
        for (std::size_t a = 0; a < actions.size(); ++a)
          if (luts[a][m]) action_counts[static_cast<std::size_t>(t)][a] += h[m];
      }
    }
  }
  for (int t = 0; t < threads; ++t) {
    for (std::size_t a = 0; a < actions.size(); ++a)
      res.actions[a].points += action_counts[static_cast<std::size_t>(t)][a];
    for (std::size_t g = 0; g < G; ++g)
      res.points_per_group[g] += group_counts[static_cast<std::size_t>(t)][g];
  }
  compact_in_place(cloud, removed, threads);
  res.output_points = cloud.size();
  res.organized_output = cloud.is_organized();
  return res;
}

}  // namespace hemline::filter
