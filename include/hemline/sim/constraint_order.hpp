// The order in which the cloth solver projects its constraints: the same Gauss–Seidel result as
// the order the constraints were made in (mesh order), bit for bit, in less time.
#pragma once

#include <array>
#include <vector>

namespace hemline::sim {

/// The particles a constraint touches: up to four, unused slots −1 (an edge: {a, b, −1, −1}).
using ConstraintParticles = std::array<int, 4>;

/// A permutation of the constraints (order[k] = index of the constraint projected k-th) whose
/// Gauss–Seidel projections equal those in index order bit for bit: constraints that share a
/// particle keep their relative order, so every particle sees the same updates in the same
/// sequence and every constraint reads the same positions. Within that freedom a constraint is
/// placed, where one is ready, so that it shares no particle with the `window` constraints before
/// it (the lowest ready index that does; else the lowest ready index): in mesh order consecutive
/// edges share a particle and each waits for the previous one's square root and division; apart,
/// the processor overlaps them.
/// @throws InvalidArgument if window < 0 or a particle index is outside [−1, n_particles).
std::vector<int> overlapped_order(int n_particles, const std::vector<ConstraintParticles>& parts,
                                  int window);

}  // namespace hemline::sim
