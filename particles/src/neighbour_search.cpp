#include "particles/neighbour_search.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>
#include <stdexcept>
#include <string>

namespace lbmix::particles {

namespace {
// A cell count above this many per sphere only costs memory and empty-cell visits.
constexpr double kMaxCellsPerSphere = 4.0;
// Fewer spheres than this search on one thread (a parallel region costs more than their pairs).
constexpr std::size_t kParallelMinSpheres = 512;

int cell_index(double x, double lo, double width, int n) {
  const int c = static_cast<int>(std::floor((x - lo) / width));
  return std::clamp(c, 0, n - 1);
}
} // namespace

void NeighbourSearch::build(std::span<const Eigen::Vector3d> x, std::span<const double> radius,
                            const Box& box, double gap_cutoff) {
  const std::size_t n = x.size();
  pairs_.clear();
  double a_max = 0.0;
  for (double a : radius)
    a_max = std::max(a_max, a);
  const double reach = 2.0 * a_max + std::max(gap_cutoff, 0.0);

  // Cells at least `reach` wide, so that every pair within the cutoff sits in adjacent cells.
  std::array<double, 3> width{};
  long long total = 1;
  for (int k = 0; k < 3; ++k) {
    const double L = box.length(k);
    if (!(L > 0.0))
      throw std::invalid_argument("NeighbourSearch: box length must be positive on axis " +
                                  std::to_string(k));
    if (box.periodic[k] && !(L > reach))
      throw std::invalid_argument("NeighbourSearch: periodic length on axis " + std::to_string(k) +
                                  " must exceed 2 a_max + gap cutoff (a sphere would meet its own image)");
    n_cells_[k] = reach > 0.0 ? std::max(1, static_cast<int>(std::floor(L / reach))) : 1;
    total *= n_cells_[k];
  }
  const double limit = std::max(27.0, kMaxCellsPerSphere * static_cast<double>(n));
  if (static_cast<double>(total) > limit) {
    const double f = std::cbrt(limit / static_cast<double>(total));
    total = 1;
    for (int k = 0; k < 3; ++k) {
      n_cells_[k] = std::max(1, static_cast<int>(std::floor(n_cells_[k] * f)));
      total *= n_cells_[k];
    }
  }
  for (int k = 0; k < 3; ++k)
    width[k] = box.length(k) / n_cells_[k];

  // Counting sort of the spheres by cell.
  cell_of_.resize(n);
  cell_start_.assign(static_cast<std::size_t>(total) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = cell_index(x[i][0], box.lo[0], width[0], n_cells_[0]);
    const int cy = cell_index(x[i][1], box.lo[1], width[1], n_cells_[1]);
    const int cz = cell_index(x[i][2], box.lo[2], width[2], n_cells_[2]);
    cell_of_[i] = static_cast<std::uint32_t>(cx + n_cells_[0] * (cy + n_cells_[1] * cz));
    ++cell_start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 0; c < static_cast<std::size_t>(total); ++c)
    cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  {
    adj_start_.assign(cell_start_.begin(), cell_start_.end() - 1); // reused as fill cursor
    for (std::size_t i = 0; i < n; ++i)
      sorted_[adj_start_[cell_of_[i]]++] = static_cast<std::uint32_t>(i);
  }

  // Full shell around each sphere, keeping i < j: deterministic order (by i, then cell offset).
  // The pairs of spheres [i0, i1) into `out`, in that order.
  const Eigen::Vector3d L = box.lengths();
  auto pairs_from = [&](std::size_t i0, std::size_t i1, std::vector<NeighbourPair>& out) {
    for (std::size_t i = i0; i < i1; ++i) {
      const int c = static_cast<int>(cell_of_[i]);
      const int ci[3] = {c % n_cells_[0], (c / n_cells_[0]) % n_cells_[1], c / (n_cells_[0] * n_cells_[1])};
      for (int oz = -1; oz <= 1; ++oz) {
        for (int oy = -1; oy <= 1; ++oy) {
          for (int ox = -1; ox <= 1; ++ox) {
            const int o[3] = {ox, oy, oz};
            int cc[3];
            std::array<std::int8_t, 3> image{0, 0, 0};
            bool skip = false;
            for (int k = 0; k < 3 && !skip; ++k) {
              cc[k] = ci[k] + o[k];
              if (cc[k] < 0 || cc[k] >= n_cells_[k]) {
                if (!box.periodic[k]) {
                  skip = true;
                } else if (cc[k] < 0) {
                  cc[k] += n_cells_[k];
                  image[k] = -1;
                } else {
                  cc[k] -= n_cells_[k];
                  image[k] = 1;
                }
              }
            }
            if (skip)
              continue;
            const Eigen::Vector3d shift(image[0] * L[0], image[1] * L[1], image[2] * L[2]);
            const std::size_t nc =
                static_cast<std::size_t>(cc[0] + n_cells_[0] * (cc[1] + n_cells_[1] * cc[2]));
            for (std::uint32_t q = cell_start_[nc]; q < cell_start_[nc + 1]; ++q) {
              const std::uint32_t j = sorted_[q];
              if (j <= i)
                continue;
              const double reach_ij = radius[i] + radius[j] + gap_cutoff;
              if (reach_ij <= 0.0)
                continue;
              if ((x[j] + shift - x[i]).squaredNorm() < reach_ij * reach_ij)
                out.push_back({static_cast<std::uint32_t>(i), j, image});
            }
          }
        }
      }
    }
  };
  // Many spheres: each thread its contiguous range of i into its own list, the lists joined in
  // range order, which is the serial order (the same pairs in the same order for any thread
  // count). The base tank's 3600 spheres took 6 ms a step on one thread, the other one idle.
  const int threads = omp_in_parallel() ? 1 : omp_get_max_threads();
  if (n < kParallelMinSpheres || threads < 2) {
    pairs_from(0, n, pairs_);
  } else {
    if (thread_pairs_.size() < std::size_t(threads))
      thread_pairs_.resize(std::size_t(threads));
    int team = 1;
#pragma omp parallel num_threads(threads)
    {
      const std::size_t t = std::size_t(omp_get_thread_num()), T = std::size_t(omp_get_num_threads());
#pragma omp single
      team = int(T);
      auto& out = t == 0 ? pairs_ : thread_pairs_[t]; // the first range straight into the list
      out.clear();
      pairs_from(n * t / T, n * (t + 1) / T, out);
    }
    for (int t = 1; t < team; ++t)
      pairs_.insert(pairs_.end(), thread_pairs_[std::size_t(t)].begin(), thread_pairs_[std::size_t(t)].end());
  }

  // Pair ids per sphere (CSR), both roles.
  adj_start_.assign(n + 1, 0);
  for (const auto& p : pairs_) {
    ++adj_start_[p.i + 1];
    ++adj_start_[p.j + 1];
  }
  for (std::size_t i = 0; i < n; ++i)
    adj_start_[i + 1] += adj_start_[i];
  adjacency_.resize(2 * pairs_.size());
  cell_of_.assign(adj_start_.begin(), adj_start_.end() - 1); // reused as fill cursor
  for (std::uint32_t id = 0; id < pairs_.size(); ++id) {
    adjacency_[cell_of_[pairs_[id].i]++] = id;
    adjacency_[cell_of_[pairs_[id].j]++] = id;
  }
}

std::vector<NeighbourPair> brute_force_pairs(std::span<const Eigen::Vector3d> x,
                                             std::span<const double> radius, const Box& box,
                                             double gap_cutoff) {
  std::vector<NeighbourPair> out;
  const int r[3] = {box.periodic[0] ? 1 : 0, box.periodic[1] ? 1 : 0, box.periodic[2] ? 1 : 0};
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = i + 1; j < x.size(); ++j)
      for (int ix = -r[0]; ix <= r[0]; ++ix)
        for (int iy = -r[1]; iy <= r[1]; ++iy)
          for (int iz = -r[2]; iz <= r[2]; ++iz) {
            const Eigen::Vector3d shift(ix * box.length(0), iy * box.length(1), iz * box.length(2));
            const double reach = radius[i] + radius[j] + gap_cutoff;
            if (reach > 0.0 && (x[j] + shift - x[i]).squaredNorm() < reach * reach)
              out.push_back({static_cast<std::uint32_t>(i),
                             static_cast<std::uint32_t>(j),
                             {static_cast<std::int8_t>(ix), static_cast<std::int8_t>(iy),
                              static_cast<std::int8_t>(iz)}});
          }
  return out;
}

} // namespace lbmix::particles
