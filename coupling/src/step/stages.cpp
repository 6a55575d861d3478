#include "coupling/step/stages.hpp"

#include "coupling/errors.hpp"
#include "coupling/io/checkpoint.hpp"

#include "ibm/block_forcing.hpp"
#include "ibm/transfer.hpp"
#include "particles/implicit_lubrication.hpp"
#include "particles/velocity_update.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <limits>
#include <omp.h>
#include <stdexcept>
#include <thread>

#include "octet.hpp"

namespace lbmix::coupling {

namespace {

// One round of a spin-wait: a pause (fewer wasted issue slots and a quicker exit on x86), and
// after a while the processor given up each round, so that a thread waiting for one that shares
// its core (more threads than cores) does not hold it up.
inline void cpu_relax(int& spins) {
  if (++spins > 4096) {
    std::this_thread::yield();
    return;
  }
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

ibm::GridView<double> grid_view(lbm::Lattice<double>& lat) {
  ibm::GridView<double> g;
  g.n = lat.size();
  for (int a = 0; a < 3; ++a) {
    g.periodic[a] = lat.config().boundaries.periodic(a);
    g.u[a] = lat.velocity(a);
    g.force[a] = lat.force(a);
  }
  g.spacing = 1.0;
  return g;
}

// ---------------------------------------------------------------------------------------------
// Supports of the IB forcing (IbSupports). The fluid stage plans the coming forcing's supports
// before its step, so that the step itself can sample u* there (lbm::Lattice::VelocitySample) and
// reset the last forcing's force once it has used it; the forcing then adopts them.

// Mask bits: the coming (or current) supports, and the last forcing's supports whose force the
// next fluid step resets (lbm::Lattice::VelocitySample::reset).
constexpr std::uint8_t kSupportBit = 1;
constexpr std::uint8_t kResetBit = lbm::Lattice<double>::kResetBit;
static_assert((kSupportBit & kResetBit) == 0);
// With kSupportBit, on every stencil node of the non-sphere bodies' markers (also where a sphere's
// support holds it): the cells their block forcing gathers and scatters. Cleared with the others
// when the supports move on (plan_supports' unmarking writes the whole byte).
constexpr std::uint8_t kOtherBit = 4;
static_assert((kOtherBit & (kSupportBit | kResetBit)) == 0);

// Runs the body fn(c0, c1) on each thread with its own slab of planes [c0, c1) of cells (a run lies
// within one row, so each cell of a run is written by the thread that owns its plane: no two
// threads write one cell).
template <class Fn>
void for_slabs(const lbm::Lattice<double>& lat, bool parallel, Fn&& fn) {
  const auto n = lat.size();
  const std::size_t plane = std::size_t(n[0]) * std::size_t(n[1]), planes = std::size_t(n[2]);
#pragma omp parallel if (parallel)
  {
    const std::size_t t = std::size_t(omp_get_thread_num()), threads = std::size_t(omp_get_num_threads());
    fn(planes * t / threads * plane, planes * (t + 1) / threads * plane);
  }
}

// A run's mask bytes set to `value`, or OR-ed with `bits`: 32 bytes at a time, the last (or only:
// a sphere's runs are 1-20 cells) as one masked AVX-512 access; a byte loop instead is six times
// slower on Zen 5 (its read-modify-writes of consecutive bytes: the base tank's 900 000 runs a step
// took 15 ms to mark). Without AVX-512 (word_run): 8-byte words, the last one overlapping the one
// before where the count is not a multiple of 8, and a shorter run as two overlapping words of 4, 2
// or 1 bytes; every word loaded before the stores that overlap it (a load across a store just made
// waits for it to reach the cache). Both operations give the same byte where words overlap.
template <class Op>
inline void word_run(std::uint8_t* p, std::uint32_t count, Op op) {
  auto two = [&]<class W>(W, std::uint32_t second) {
    W a, b;
    std::memcpy(&a, p, sizeof a);
    std::memcpy(&b, p + second, sizeof b);
    a = op(a);
    b = op(b);
    std::memcpy(p, &a, sizeof a);
    std::memcpy(p + second, &b, sizeof b);
  };
  if (count >= 8) {
    std::uint64_t tail;
    std::memcpy(&tail, p + count - 8, sizeof tail);
    for (std::uint32_t k = 0; k + 8 <= count; k += 8) {
      std::uint64_t w;
      std::memcpy(&w, p + k, sizeof w);
      w = op(w);
      std::memcpy(p + k, &w, sizeof w);
    }
    tail = op(tail);
    std::memcpy(p + count - 8, &tail, sizeof tail);
  } else if (count >= 4) {
    two(std::uint32_t{}, count - 4);
  } else if (count >= 2) {
    two(std::uint16_t{}, count - 2);
  } else if (count == 1) {
    *p = op(*p);
  }
}
inline void fill_run(std::uint8_t* p, std::uint32_t count, std::uint8_t value) {
#if defined(__AVX512BW__) && defined(__AVX512VL__)
  const __m256i v = _mm256_set1_epi8(char(value));
  for (; count >= 32; count -= 32, p += 32)
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), v);
  if (count > 0)
    _mm256_mask_storeu_epi8(p, __mmask32((1u << count) - 1u), v);
#else
  const std::uint64_t v = 0x0101010101010101ull * value;
  word_run(p, count, [v]<class W>(W) { return W(v); });
#endif
}
inline void or_run(std::uint8_t* p, std::uint32_t count, std::uint8_t bits) {
#if defined(__AVX512BW__) && defined(__AVX512VL__)
  const __m256i v = _mm256_set1_epi8(char(bits));
  for (; count >= 32; count -= 32, p += 32) {
    auto* q = reinterpret_cast<__m256i*>(p);
    _mm256_storeu_si256(q, _mm256_or_si256(_mm256_loadu_si256(q), v));
  }
  if (count > 0) {
    const __mmask32 k = __mmask32((1u << count) - 1u);
    _mm256_mask_storeu_epi8(p, k, _mm256_or_si256(_mm256_maskz_loadu_epi8(k, p), v));
  }
#else
  const std::uint64_t v = 0x0101010101010101ull * bits;
  word_run(p, count, [v]<class W>(W w) { return W(w | W(v)); });
#endif
}

// Calls fn(run) for each of the spheres' runs in the cells [c0, c1) (a slab of whole planes), in
// their order; the runs of a sphere whose box lies outside the slab's planes are skipped whole.
// (run_begin holds the spheres' ranges wherever they have runs: plan_supports and the checkpoint's
// restore set both.)
template <class Fn>
void for_runs_in(const lbm::Lattice<double>& lat, const IbSupportCells& sc, std::size_t c0, std::size_t c1,
                 Fn&& fn) {
  const auto n = lat.size();
  const std::size_t plane = std::size_t(n[0]) * std::size_t(n[1]);
  const long long z0 = (long long)(c0 / plane), z1 = (long long)((c1 + plane - 1) / plane);
  for (std::size_t i = 0; i < sc.sphere_box.size(); ++i) {
    const auto& b = sc.sphere_box[i];
    const bool inside = b[4] >= 0 && b[5] < n[2]; // (not across a periodic face)
    if (inside && (b[5] < z0 || b[4] >= z1))
      continue;
    for (std::size_t k = sc.run_begin[i]; k < sc.run_begin[i + 1]; ++k) {
      const auto& r = sc.runs[k];
      if (r.cell >= c0 && r.cell < c1)
        fn(r);
    }
  }
}

// The coming forcing's supports at the bodies' current poses (the other bodies' markers posed
// here) into sup.next, and the mask moved from the last supports to them: kSupportBit on the coming
// ones, and, unless they were reset already (a plan not adopted yet: a stage list that runs the
// fluid stage twice before a forcing), kResetBit on the last ones, whose force stays until the
// fluid step or adopt_supports resets it. The spheres' runs are found in parallel (contiguous
// ranges of spheres per thread, joined in sphere order: the same runs for any thread count).
void plan_supports(SystemState& s) {
  auto& lat = *s.fluid;
  auto& sup = s.supports;
  const bool reset = !sup.next_marked;
  const IbSupportCells& marked = sup.next_marked ? sup.next : static_cast<const IbSupportCells&>(sup);
  sup.next_marked = true;
  sup.force_reset = false;
  auto& next = sup.next;
  sup.planned_step = s.step;
  const auto n = lat.size();
  const std::size_t ns = s.spheres.size();
  next.sphere_box.resize(ns);
  next.sphere_ball.resize(ns);
  const double reach = ibm::kernel_half_width(s.config.kernel) + 1.0;
  const std::array<bool, 3> periodic{s.box.periodic[0], s.box.periodic[1], s.box.periodic[2]};
  const int threads = omp_get_max_threads();
  const bool parallel = ns >= 16 && threads > 1;
  // The marks of the last supports (or of the plan not adopted yet): kResetBit or cleared. A plan
  // not adopted is `next` itself, replanned below: unmarked first.
  std::uint8_t* mask = sup.mask.data();
  const std::uint8_t old_mark = reset ? kResetBit : 0;
  auto unmark = [&](std::size_t c0, std::size_t c1) {
    for_runs_in(lat, marked, c0, c1,
                [&](const ibm::BlockRun& r) { fill_run(mask + r.cell, r.count, old_mark); });
    for (const auto idx : marked.body_cells)
      if (idx >= c0 && idx < c1)
        mask[idx] = old_mark;
  };
  if (!reset)
    for_slabs(lat, parallel, unmark);
  if (sup.thread_scratch.size() < std::size_t(threads))
    sup.thread_scratch.resize(std::size_t(threads));
  next.run_begin.resize(ns + 1);
  next.run_begin[0] = 0;
  sup.run_thread.resize(ns);
  sup.run_local.resize(ns);
  // The spheres' runs, taken 16 spheres at a time by whichever thread is free, each thread's into its
  // own vector; then placed in sphere order. The same runs for any thread count.
#pragma omp parallel if (parallel)
  {
    const std::size_t t = std::size_t(omp_get_thread_num());
    auto& mine = sup.thread_scratch[t].runs;
    mine.clear();
    // Room for all of the last plan's runs and a quarter more: a thread may take any share of them.
    const std::size_t room = marked.runs.size() + marked.runs.size() / 4;
    if (mine.capacity() < room)
      mine.reserve(room);
#pragma omp for schedule(dynamic, 16)
    for (std::size_t i = 0; i < ns; ++i) {
      const std::array<double, 3> c{s.spheres.position[i][0], s.spheres.position[i][1],
                                    s.spheres.position[i][2]};
      const std::array<int, 6> b = support_box(n, periodic, c, s.input_radius[i] + reach);
      next.sphere_box[i] = b;
      next.sphere_ball[i] = {c[0], c[1], c[2], sphere_support_bound(s, i)};
      const std::size_t local = mine.size();
      support_runs(n, periodic, b, sphere_support(s, i, c), mine);
      sup.run_thread[i] = std::uint32_t(t);
      sup.run_local[i] = local;
      next.run_begin[i + 1] = mine.size() - local; // its count until summed below
    }
#pragma omp single
    {
      for (std::size_t i = 0; i < ns; ++i)
        next.run_begin[i + 1] += next.run_begin[i];
      next.runs.resize(next.run_begin[ns]);
    }
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < ns; ++i) {
      const auto& from = sup.thread_scratch[sup.run_thread[i]].runs;
      const auto first = from.begin() + std::ptrdiff_t(sup.run_local[i]);
      std::copy(first, first + std::ptrdiff_t(next.run_begin[i + 1] - next.run_begin[i]),
                next.runs.begin() + std::ptrdiff_t(next.run_begin[i]));
    }
  }
  // The mask: the last supports to reset, then the coming ones; each thread its slab.
  for_slabs(lat, parallel, [&](std::size_t c0, std::size_t c1) {
    if (reset)
      unmark(c0, c1);
    for_runs_in(lat, next, c0, c1,
                [&](const ibm::BlockRun& r) { or_run(mask + r.cell, r.count, kSupportBit); });
  });
  // Other bodies (the impeller): the stencil cells of their markers, posed here (the spheres'
  // markers are posed by the forcing, each right before its own forcing into its thread's scratch
  // set, where they are then read from cache), with the stencils the transfer itself uses (so that no cell
  // the forcing reads or writes is left unmarked).
  next.body_cells.clear();
  next.body_box = {0, -1, 0, -1, 0, -1};
  const std::size_t first_other = s.spheres.size();
  if (first_other == s.body_count())
    return;
  ibm::pose_markers(s.bodies, s.markers, first_other, s.body_count());
  const ibm::Kernel kernel = s.config.kernel;
  const int w = ibm::kernel_width(kernel);
  const std::size_t m_begin = s.bodies.marker_begin[first_other], m_end = s.markers.size();
  // Each thread marks the stencil cells in its slab of planes (as the spheres' runs above), over all
  // the markers, into its own list; the lists are then joined in thread order (the cells' order
  // depends on the thread count; nothing reads it in order: the checkpoint stores them sorted), from
  // the nodes of the markers' stencils (ibm::axis_stencil_nodes).
  const bool parallel_cells = m_end - m_begin >= 4096 && threads > 1;
  const std::size_t plane = std::size_t(n[0]) * std::size_t(n[1]);
  constexpr std::array<int, 6> no_box{std::numeric_limits<int>::max(), std::numeric_limits<int>::min(),
                                      std::numeric_limits<int>::max(), std::numeric_limits<int>::min(),
                                      std::numeric_limits<int>::max(), std::numeric_limits<int>::min()};
  std::array<int, 6> box = no_box;
  std::size_t n_threads = 1;
#pragma omp parallel if (parallel_cells)
  {
    const std::size_t t = std::size_t(omp_get_thread_num()), T = std::size_t(omp_get_num_threads());
    const int z0 = int(std::size_t(n[2]) * t / T), z1 = int(std::size_t(n[2]) * (t + 1) / T);
    auto& cells = sup.thread_scratch[t].cells;
    cells.clear();
    // Their box from the stencils' first nodes unwrapped (as a sphere's box: block_forcing.hpp maps a
    // stencil's nodes from its unwrapped start), clamped as a sphere's (ibm::clamp_box); the same on
    // every thread (min and max), kept from thread 0.
    std::array<int, 6> b = no_box;
    for (std::size_t m = m_begin; m < m_end; ++m) {
      int node[3][4];
      for (int a = 0; a < 3; ++a) {
        const int lo = ibm::axis_stencil_nodes(kernel, s.markers.position[a][m], n[a], periodic[a], node[a]);
        b[std::size_t(2 * a)] = std::min(b[std::size_t(2 * a)], lo);
        b[std::size_t(2 * a + 1)] = std::max(b[std::size_t(2 * a + 1)], lo + w - 1);
      }
      for (int k = 0; k < w; ++k) {
        if (node[2][k] < z0 || node[2][k] >= z1)
          continue;
        for (int j = 0; j < w; ++j) {
          const std::size_t row =
              std::size_t(node[2][k]) * plane + std::size_t(node[1][j]) * std::size_t(n[0]);
          for (int i = 0; i < w; ++i) {
            const std::size_t idx = row + std::size_t(node[0][i]);
            if (!(mask[idx] & kSupportBit))
              cells.push_back(idx);
            mask[idx] |= kSupportBit | kOtherBit;
          }
        }
      }
    }
    if (t == 0) {
      box = b;
      n_threads = T;
    }
  }
  for (std::size_t t = 0; t < n_threads; ++t)
    next.body_cells.insert(next.body_cells.end(), sup.thread_scratch[t].cells.begin(),
                           sup.thread_scratch[t].cells.end());
  if (m_end > m_begin)
    next.body_box = ibm::clamp_box(n, periodic, box);
}

// Undoes the last forcing where the fluid step has not (sup.force_reset): its force lived only
// inside its supports (spreading never leaves a body's support), so resetting them to the body
// force clears it. Then the planned supports become the current ones.
void adopt_supports(SystemState& s) {
  auto& lat = *s.fluid;
  auto& sup = s.supports;
  if (!sup.force_reset) {
    const auto& bf = s.config.body_force;
    double* fx = lat.force(0);
    double* fy = lat.force(1);
    double* fz = lat.force(2);
    std::uint8_t* mask = sup.mask.data();
    const bool parallel = sup.runs.size() + sup.body_cells.size() > 4096;
    for_slabs(lat, parallel, [&](std::size_t c0, std::size_t c1) {
      for (const auto& r : sup.runs) {
        if (r.cell < c0 || r.cell >= c1)
          continue;
        for (std::uint32_t k = 0; k < r.count; ++k) {
          fx[r.cell + k] = bf[0];
          fy[r.cell + k] = bf[1];
          fz[r.cell + k] = bf[2];
          mask[r.cell + k] &= std::uint8_t(~kResetBit);
        }
      }
      for (const auto idx : sup.body_cells)
        if (idx >= c0 && idx < c1) {
          for (int a = 0; a < 3; ++a)
            lat.force(a)[idx] = bf[a];
          mask[idx] &= std::uint8_t(~kResetBit);
        }
    });
  }
  std::swap(static_cast<IbSupportCells&>(sup), sup.next);
  sup.next_marked = false;
  sup.force_reset = false;
}

// ---------------------------------------------------------------------------------------------
class FluidStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override {
    if (s.body_count() == 0) {
      s.fluid->step();
      return;
    }
    // u* = (sum c f + F_body)/rho at the coming supports, where the step resets the last forcing's
    // force to the body force: the velocity the collision after this step produces (stages.hpp).
    plan_supports(s);
    auto& mask = s.supports.mask;
    // whole_chunks: the velocity array is u*'s scratch, read at the supports only (the outputs
    // compute the whole field afresh).
    s.fluid->step({mask.data(), s.config.body_force, 1.0, kSupportBit, mask.data(), true});
    s.supports.force_reset = s.fluid->config().with_force; // the step reset the last force
  }

private:
  StageInfo info_{"fluid", "fluid", "populations, force density, body poses, last step's supports",
                  "populations (one collide-and-stream, Guo forcing, half-way bounce-back walls); the "
                  "coming IB supports and u* there; the last forcing's force reset to the body force"};
};

// ---------------------------------------------------------------------------------------------
class IbForcingStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport& rep) override {
    if (s.body_count() == 0)
      return;
    auto& lat = *s.fluid;
    // The fluid stage planned the supports and sampled u* there; without it (a stage list without
    // the fluid stage, or a step begun elsewhere), plan and sample here, the same values.
    const bool sampled = s.supports.planned_step == s.step;
    if (!sampled)
      plan_supports(s);
    adopt_supports(s);
    if (!sampled)
      lat.compute_macroscopic(nullptr, lat.velocity(0), lat.velocity(1), lat.velocity(2),
                              s.supports.mask.data(), 1.0);
    const auto g = grid_view(lat);
    ibm::ForcingConfig fc;
    fc.response = 1.0; // rho_f = 1, see stages.hpp
    fc.max_iterations = s.config.forcing_iterations;
    fc.tolerance = s.config.forcing_tolerance;
    fc.measure_final_error = true;
    double err_max = 0.0, err_sq = 0.0;
    int iterations = 0;
    using clock = std::chrono::steady_clock;
    auto seconds = [](clock::time_point a, clock::time_point b) {
      return std::chrono::duration<double>(b - a).count();
    };
    rep.ib_parts = {};
    // Other bodies (the impeller) first, all their markers together; the spheres then see its
    // correction.
    const std::size_t spheres = s.spheres.size(), first_other = spheres;
    const bool others = first_other < s.body_count();
    const std::size_t om0 = others ? s.bodies.marker_begin[first_other] : 0, om1 = s.markers.size();
    const bool other_on_block = others && other_block_runs(s);
    double other_err_max = 0.0, other_err_sq = 0.0;
    int other_iterations = 0;
    // On one dense block of their stencils' box, as a sphere (ibm/block_forcing.hpp): the same
    // sweeps over all their markers at once as the global forcing below, round-off apart (tested),
    // on one thread while the others force the spheres that do not overlap the box (those that do
    // wait for it); the demo tank's impeller 2.4 -> 0.6 ms a step, the base tank's 24 -> 13-19 ms
    // (its box 147 x 147 x 166 nodes, 115 MB, for 101 620 cells).
    auto force_other_block = [&] {
      const auto t_other = clock::now();
      other_block_.reshape(s.supports.body_box);
      other_block_.gather(g, other_runs_.data(), other_runs_.size());
      const auto r = ibm::block_direct_forcing(lat.size(), g.periodic, 1.0, s.config.kernel, other_block_,
                                               s.markers, om0, om1, fc, other_scratch_);
      other_block_.scatter(g, other_runs_.data(), other_runs_.size());
      other_err_max = r.max_error;
      other_err_sq = r.sum_sq_error;
      other_iterations = r.iterations;
      rep.ib_parts.other_bodies = seconds(t_other, clock::now());
    };
    if (others && !other_on_block) {
      const auto t_other = clock::now();
      copy_markers(s.markers, om0, om1, other_, true);
      plan_.build(lat.size(), g.periodic, 1.0, s.config.kernel, other_);
      const auto r = ibm::direct_forcing(g, plan_, other_, fc);
      copy_markers(other_, 0, om1 - om0, s.markers, false, om0);
      other_err_max = r.final_error.max;
      other_err_sq = r.final_error.rms * r.final_error.rms * double(om1 - om0);
      other_iterations = r.iterations;
      rep.ib_parts.other_bodies = seconds(t_other, clock::now());
    }
    if (other_on_block && spheres == 0)
      force_other_block();
    // The spheres, each on its own dense block (ibm/block_forcing.hpp). Spheres are grouped into
    // cells at least one support box wide; cells are coloured by the parity of their indices, so two
    // cells of a colour are a cell apart and their spheres' boxes cannot share a node. The order is
    // colour by colour, the cells of a colour in any order (the largest first), the spheres of a
    // cell in index order. Spheres whose supports share no node commute (they read and write
    // disjoint cells), so instead of a barrier after each colour a sphere waits only for the
    // spheres before it in that order, in other cells, whose supports overlap its own
    // (sphere_dependencies): the threads take the cells one by one in that order, and the result is
    // the same for any thread count.
    if (spheres > 0) {
      // Each sphere's load is taken right after its sweeps, from its markers in cache; the body loads
      // stage adds the other bodies'.
      for (int d = 0; d < 3; ++d) {
        s.loads.force[std::size_t(d)].assign(s.body_count(), 0.0);
        s.loads.torque[std::size_t(d)].assign(s.body_count(), 0.0);
      }
      colour_cells(s);
      sphere_dependencies(s);
      // The spheres whose support box meets the other bodies' box wait for their forcing.
      waits_other_.assign(spheres, 0);
      if (other_on_block)
        for (std::size_t i = 0; i < spheres; ++i)
          waits_other_[i] = boxes_meet(s, s.supports.sphere_box[i], s.supports.body_box);
      std::uint8_t other_done = 0;
      sphere_error_.assign(spheres, {0.0, 0.0});
      sphere_iterations_.assign(spheres, 0);
      done_.assign(spheres, 0);
      const int threads = omp_get_max_threads();
      if (int(work_.size()) < threads)
        work_.resize(std::size_t(threads));
      for (auto& w : work_)
        w.parts = {};
      const bool parallel = spheres >= 8 && threads > 1;
      std::atomic<std::size_t> next_cell{0};
#pragma omp parallel if (parallel)
      {
        if (other_on_block) {
#pragma omp single nowait
          {
            force_other_block();
            std::atomic_ref<std::uint8_t>(other_done).store(1, std::memory_order_release);
          }
        }
        auto& w = work_[std::size_t(omp_get_thread_num())];
        auto force_sphere = [&](std::size_t i) {
          const auto t0 = clock::now();
          w.block.reshape(s.supports.sphere_box[i]);
          const ibm::BlockRun* runs = s.supports.runs.data() + s.supports.run_begin[i];
          const std::size_t n_runs = s.supports.run_begin[i + 1] - s.supports.run_begin[i];
          w.block.gather(g, runs, n_runs);
          const auto t1 = clock::now();
          const std::size_t b = s.sphere_body[i];
          ibm::pose_body_into(s.bodies, b, w.markers);
          const auto t2 = clock::now();
          const auto r = ibm::block_direct_forcing(lat.size(), g.periodic, 1.0, s.config.kernel, w.block,
                                                   w.markers, 0, w.markers.size(), fc, w.scratch);
          ibm::body_load(s.bodies, b, w.markers, 0, 1.0, s.loads);
          const auto t3 = clock::now();
          w.block.scatter(g, runs, n_runs);
          w.parts.sphere_gather += seconds(t0, t1);
          w.parts.sphere_pose += seconds(t1, t2);
          w.parts.sphere_sweeps += seconds(t2, t3);
          w.parts.sphere_scatter += seconds(t3, clock::now());
          sphere_error_[i] = {r.max_error, r.sum_sq_error};
          sphere_iterations_[i] = r.iterations;
        };
        for (;;) {
          const std::size_t k = next_cell.fetch_add(1, std::memory_order_relaxed);
          if (k >= colour_cells_.size())
            break;
          const std::size_t cell = colour_cells_[k];
          for (std::size_t q = cell_begin_[cell]; q < cell_begin_[cell + 1]; ++q) {
            const std::size_t i = cell_spheres_[q];
            // The spheres it waits for lie in cells taken before its own, so they finish (by
            // induction over the order) and the wait ends; acquire: their scatter's writes to the
            // grid are seen here.
            const auto t_wait = clock::now();
            if (waits_other_[i])
              for (int spins = 0;
                   std::atomic_ref<std::uint8_t>(other_done).load(std::memory_order_acquire) == 0;)
                cpu_relax(spins);
            for (std::size_t d = dep_begin_[i]; d < dep_begin_[i + 1]; ++d)
              for (int spins = 0;
                   std::atomic_ref<std::uint8_t>(done_[deps_[d]]).load(std::memory_order_acquire) == 0;)
                cpu_relax(spins);
            w.parts.sphere_wait += seconds(t_wait, clock::now());
            force_sphere(i);
            std::atomic_ref<std::uint8_t>(done_[i]).store(1, std::memory_order_release);
          }
        }
      }
      for (const auto& w : work_)
        rep.ib_parts += w.parts;
      s.sphere_loads_step = s.step;
    }
    // The other bodies' error first, then the spheres' in sphere order: a fixed order of sums,
    // independent of the threads.
    if (others) {
      err_max = std::max(err_max, other_err_max);
      err_sq += other_err_sq;
      iterations = std::max(iterations, other_iterations);
    }
    for (std::size_t i = 0; i < spheres; ++i) {
      err_max = std::max(err_max, sphere_error_[i][0]);
      err_sq += sphere_error_[i][1];
      iterations = std::max(iterations, sphere_iterations_[i]);
    }
    const double nm = double(std::max<std::size_t>(1, s.markers.size()));
    rep.no_slip = {err_max, std::sqrt(err_sq / nm)};
    rep.forcing_iterations = iterations;
  }

private:
  // The runs of the non-sphere bodies' cells (kOtherBit) in their box (unwrapped: its rows may
  // cross a periodic face, where a run ends), row by row, into other_runs_; false (the global
  // forcing instead) when there is none or the block would exceed max(2^20, cells / 8) nodes or
  // 2^25 (32 bytes a node: at most 5 bytes a lattice cell, with the reserve, against the lattice's
  // some 200; the memory estimate's margin holds it).
  bool other_block_runs(const SystemState& s) {
    const auto& bx = s.supports.body_box;
    if (bx[1] < bx[0] || bx[3] < bx[2] || bx[5] < bx[4])
      return false;
    const auto& lat = *s.fluid;
    const auto n = lat.size();
    const std::size_t nbx = std::size_t(bx[1] - bx[0] + 1), nby = std::size_t(bx[3] - bx[2] + 1),
                      nbz = std::size_t(bx[5] - bx[4] + 1);
    const std::size_t limit = std::min(std::size_t(1) << 25, std::max(std::size_t(1) << 20, lat.cells() / 8));
    if (nbx * nby * nbz > limit)
      return false;
    auto wrap = [](int i, int m) { return (i % m + m) % m; };
    const std::uint8_t* mask = s.supports.mask.data();
    const std::uint64_t any = 0x0101010101010101ull * kOtherBit;
    other_runs_.clear();
    for (std::size_t z = 0; z < nbz; ++z)
      for (std::size_t y = 0; y < nby; ++y) {
        const std::size_t row = lat.index(0, wrap(bx[2] + int(y), n[1]), wrap(bx[4] + int(z), n[2]));
        const std::uint32_t block_row = std::uint32_t((z * nby + y) * nbx);
        // The row in pieces that do not cross the periodic x face.
        for (std::size_t p0 = 0; p0 < nbx;) {
          const std::size_t gx0 = std::size_t(wrap(bx[0] + int(p0), n[0]));
          const std::size_t p1 = std::min(nbx, p0 + (std::size_t(n[0]) - gx0));
          const std::uint8_t* m = mask + row + gx0; // m[x - p0]: the cell of box column x
          for (std::size_t x = p0; x < p1;) {
            if (!(m[x - p0] & kOtherBit)) {
              // Most of the box is empty: 8 unmarked bytes skipped at once.
              std::uint64_t v = 1;
              if (x + 8 <= p1)
                std::memcpy(&v, m + (x - p0), 8);
              x += (x + 8 <= p1 && !(v & any)) ? 8 : 1;
              continue;
            }
            std::size_t e = x + 1;
            while (e < p1 && (m[e - p0] & kOtherBit))
              ++e;
            other_runs_.push_back({row + gx0 + (x - p0), block_row + std::uint32_t(x), std::uint32_t(e - x)});
            x = e;
          }
          p0 = p1;
        }
      }
    return true;
  }

  // Whether two boxes (lo, hi per axis; unwrapped on periodic axes, where either may also span the
  // axis) share a node, with the periodic images of the second.
  static bool boxes_meet(const SystemState& s, const std::array<int, 6>& a, const std::array<int, 6>& b) {
    const auto n = s.fluid->size();
    for (std::size_t d = 0; d < 3; ++d) {
      const int a0 = a[2 * d], a1 = a[2 * d + 1], b0 = b[2 * d], b1 = b[2 * d + 1];
      bool meet = false;
      if (!s.box.periodic[d])
        meet = a0 <= b1 && b0 <= a1;
      else if (a1 - a0 + 1 >= n[d] || b1 - b0 + 1 >= n[d])
        meet = true;
      else
        for (int k = -2; k <= 2 && !meet; ++k)
          meet = a0 <= b1 + k * n[d] && b0 + k * n[d] <= a1;
      if (!meet)
        return false;
    }
    return true;
  }

  // Markers [m0, m1) of `from` into `to` (all of them: position, target, area, body) or, back, the
  // forcing's results (force and interpolated velocity) into `to` from index `at`.
  static void copy_markers(const ibm::MarkerSet& from, std::size_t m0, std::size_t m1, ibm::MarkerSet& to,
                           bool all, std::size_t at = 0) {
    if (all)
      to.resize(m1 - m0);
    for (std::size_t l = m0; l < m1; ++l) {
      const std::size_t d = all ? l - m0 : at + l;
      for (int a = 0; a < 3; ++a) {
        if (all) {
          to.position[a][d] = from.position[a][l];
          to.u_target[a][d] = from.u_target[a][l];
        }
        to.force[a][d] = from.force[a][l];
        to.u_interp[a][d] = from.u_interp[a][l];
      }
      if (all) {
        to.area[d] = from.area[l];
        to.body[d] = from.body[l];
      }
    }
  }

  // The cells and colours of the spheres (see run()), by counting sorts.
  void colour_cells(const SystemState& s) {
    const auto n = s.fluid->size();
    int width = 1;
    for (const auto& b : s.supports.sphere_box)
      for (int a = 0; a < 3; ++a)
        width = std::max(width, b[2 * a + 1] - b[2 * a] + 1);
    auto& m = m_;
    std::array<double, 3> size{};
    for (int a = 0; a < 3; ++a) {
      m[a] = std::max(1, n[a] / width);
      if (s.box.periodic[a] && m[a] > 1 && m[a] % 2 == 1)
        --m[a]; // an even count, so that the cells across a periodic face differ in parity
      size[a] = double(n[a]) / m[a];
    }
    const std::size_t cells = std::size_t(m[0]) * std::size_t(m[1]) * std::size_t(m[2]);
    const std::size_t ns = s.spheres.size();
    cell_of_.resize(ns);
    cell_begin_.assign(cells + 1, 0);
    for (std::size_t i = 0; i < ns; ++i) {
      std::array<int, 3> c{};
      for (int a = 0; a < 3; ++a)
        c[a] = std::clamp(int(std::floor((s.supports.sphere_ball[i][std::size_t(a)] + 0.5) / size[a])), 0,
                          m[a] - 1); // the centre the supports were planned at (sphere_dependencies)
      cell_of_[i] =
          std::size_t(c[0]) + std::size_t(m[0]) * (std::size_t(c[1]) + std::size_t(m[1]) * std::size_t(c[2]));
      ++cell_begin_[cell_of_[i] + 1];
    }
    for (std::size_t c = 0; c < cells; ++c)
      cell_begin_[c + 1] += cell_begin_[c];
    cell_spheres_.resize(ns);
    fill_ = cell_begin_;
    for (std::size_t i = 0; i < ns; ++i) // ascending i: the spheres of a cell in index order
      cell_spheres_[fill_[cell_of_[i]]++] = i;
    cell_markers_.assign(cells, 0);
    for (std::size_t i = 0; i < ns; ++i)
      cell_markers_[cell_of_[i]] += s.bodies.marker_count(s.sphere_body[i]);
    colour_cells_.clear();
    for (int colour = 0; colour < 8; ++colour) {
      const std::size_t colour_begin = colour_cells_.size();
      for (std::size_t c = 0; c < cells; ++c) {
        if (cell_begin_[c + 1] == cell_begin_[c])
          continue;
        const std::size_t x = c % std::size_t(m[0]), y = (c / std::size_t(m[0])) % std::size_t(m[1]),
                          z = c / (std::size_t(m[0]) * std::size_t(m[1]));
        if (int(x % 2 + 2 * (y % 2) + 4 * (z % 2)) == colour)
          colour_cells_.push_back(c);
      }
      // The cells of a colour with the most markers first, so that the threads taking them one by
      // one finish a colour together (the largest last would leave the others waiting for it
      // where the next colour's spheres overlap it). Cells of a colour share no node: the order
      // is speed only. Ties in cell order (std::sort with the cell as the second key: a stable
      // sort's order without its buffer, which std::stable_sort allocates at each call).
      std::sort(colour_cells_.begin() + std::ptrdiff_t(colour_begin), colour_cells_.end(),
                [&](std::size_t a, std::size_t b) {
                  return cell_markers_[a] != cell_markers_[b] ? cell_markers_[a] > cell_markers_[b] : a < b;
                });
    }
  }

  // For each sphere i, the spheres before it in the forcing's order (IbForcingStage::run) in other
  // cells whose support balls overlap its own: deps_[dep_begin_[i], dep_begin_[i + 1]) (those of
  // its own cell come before it on the same thread anyway). Overlapping spheres lie in neighbouring
  // cells (cells are a support box wide), so only the 27 cells around its own are searched. The
  // test is on the balls' centres (minimum image on periodic axes) with a cell of margin: a
  // dependency too many only waits, one too few would race.
  void sphere_dependencies(const SystemState& s) {
    const std::size_t ns = s.spheres.size();
    pos_.resize(ns);
    std::size_t p = 0;
    for (const std::size_t cell : colour_cells_)
      for (std::size_t j = cell_begin_[cell]; j < cell_begin_[cell + 1]; ++j)
        pos_[cell_spheres_[j]] = p++;
    dep_begin_.assign(1, 0);
    deps_.clear();
    const auto n = s.fluid->size();
    const auto& balls = s.supports.sphere_ball;
    auto overlap = [&](std::size_t i, std::size_t j) {
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        double d = balls[i][std::size_t(a)] - balls[j][std::size_t(a)];
        if (s.box.periodic[a])
          d -= n[a] * std::round(d / n[a]);
        d2 += d * d;
      }
      const double reach = balls[i][3] + balls[j][3] + 1.0;
      return d2 <= reach * reach;
    };
    for (std::size_t j = 0; j < ns; ++j) {
      const std::size_t cj = cell_of_[j];
      const int c[3] = {int(cj % std::size_t(m_[0])), int((cj / std::size_t(m_[0])) % std::size_t(m_[1])),
                        int(cj / (std::size_t(m_[0]) * std::size_t(m_[1])))};
      // The distinct neighbour indices per axis (fewer than three on an axis of one or two cells).
      int near[3][3], count[3] = {0, 0, 0};
      for (int a = 0; a < 3; ++a)
        for (int d = -1; d <= 1; ++d) {
          int v = c[a] + d;
          if (v < 0 || v >= m_[a]) {
            if (!s.box.periodic[a])
              continue;
            v = (v + m_[a]) % m_[a];
          }
          if (std::find(near[a], near[a] + count[a], v) == near[a] + count[a])
            near[a][count[a]++] = v;
        }
      for (int k = 0; k < count[0] * count[1] * count[2]; ++k) {
        const int kx = k % count[0], ky = k / count[0] % count[1], kz = k / (count[0] * count[1]);
        const std::size_t cell =
            std::size_t(near[0][kx]) +
            std::size_t(m_[0]) * (std::size_t(near[1][ky]) + std::size_t(m_[1]) * std::size_t(near[2][kz]));
        if (cell == cj)
          continue;
        for (std::size_t q = cell_begin_[cell]; q < cell_begin_[cell + 1]; ++q) {
          const std::size_t i = cell_spheres_[q];
          if (pos_[i] < pos_[j] && overlap(i, j))
            deps_.push_back(i);
        }
      }
      dep_begin_.push_back(deps_.size());
    }
  }

  struct Work {
    ibm::GridBlock block;
    ibm::BlockForcingScratch scratch;
    ibm::MarkerSet markers;    // the sphere being forced: its markers, posed here (stay in cache)
    StepReport::IbParts parts; // this thread's share of the step's (diagnostics)
  };
  ibm::SpreadPlan plan_;
  ibm::MarkerSet other_;
  ibm::GridBlock other_block_; // the non-sphere bodies' block, its runs and scratch
  std::vector<ibm::BlockRun> other_runs_;
  ibm::BlockForcingScratch other_scratch_;
  std::vector<Work> work_;
  std::vector<std::array<double, 2>> sphere_error_;
  std::vector<int> sphere_iterations_;
  std::vector<std::size_t> cell_of_, cell_begin_, cell_spheres_, fill_, colour_cells_, cell_markers_, pos_,
      dep_begin_, deps_;
  std::vector<std::uint8_t> done_;        // per sphere: its forcing is done (atomic_ref while forcing)
  std::vector<std::uint8_t> waits_other_; // per sphere: its support meets the other bodies' block
  static_assert(std::atomic_ref<std::uint8_t>::required_alignment == 1);
  std::array<int, 3> m_{1, 1, 1}; // cells per axis (set by colour_cells)
  StageInfo info_{"ib_forcing", "ibm",
                  "u* in the coming supports, body poses and velocities, last step's supports",
                  "force density (body force + IB force in the supports), velocity in the supports, the "
                  "other bodies' marker forces, the spheres' force and torque, supports"};
};

// ---------------------------------------------------------------------------------------------
class BodyLoadsStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport&) override {
    if (s.body_count() == 0)
      return;
    // The spheres' loads were taken by this step's forcing (from their markers, which only it holds);
    // the other bodies' from the marker set.
    const std::size_t spheres = s.spheres.size();
    if (spheres > 0 && s.sphere_loads_step != s.step)
      throw std::logic_error("body_loads: the spheres' loads need this step's IB forcing (a stage list with "
                             "the ib_forcing stage before body_loads)");
    if (spheres == 0)
      ibm::body_loads(s.bodies, s.markers, 1.0, s.loads);
    else
      ibm::body_loads(s.bodies, s.markers, 1.0, s.loads, spheres, s.body_count());
    if (s.config.integrator == ParticleIntegrator::InternalMomentum)
      measure_internal_momentum(s);
    for (std::size_t i = 0; i < s.spheres.size(); ++i) {
      const std::size_t b = s.sphere_body[i];
      for (int a = 0; a < 3; ++a) {
        s.ib_force[i][a] = s.loads.force[a][b];
        s.ib_torque[i][a] = s.loads.torque[a][b];
      }
    }
  }

private:
  // Velocity after the forcing sweeps (the one the next collision sees) in each sphere's support
  // box, weighted by phi = clamp(a + 1/2 - |x - c|, 0, 1), a linear volume fraction across the
  // surface whose integral is the sphere volume to O(dx^2). Parallel over spheres, each summed in
  // a fixed order: independent of the thread count. Distances use the minimum image on periodic
  // axes: a support box that spans a whole periodic axis was clamped to [0, n) (plan_supports), so
  // its nodes are not all on the sphere's side of the box.
  static void measure_internal_momentum(SystemState& s) {
    const auto& lat = *s.fluid;
    const auto n = lat.size();
    if (s.supports.sphere_box.size() != s.spheres.size())
      throw std::logic_error(
          "body_loads: the internal-fluid momentum needs the IB forcing's supports (a stage "
          "list with the ib_forcing stage before body_loads)");
    s.prev_internal_p.swap(s.internal_p);
    s.prev_internal_l.swap(s.internal_l);
    const std::ptrdiff_t count = std::ptrdiff_t(s.spheres.size());
#pragma omp parallel for schedule(dynamic) if (count > 16)
    for (std::ptrdiff_t ii = 0; ii < count; ++ii) {
      const std::size_t i = std::size_t(ii);
      const auto& sb = s.supports.sphere_box[i];
      const Eigen::Vector3d c = s.spheres.position[i];
      const double a = s.spheres.radius[i];
      const int nbx = sb[1] - sb[0] + 1, nby = sb[3] - sb[2] + 1;
      double p0 = 0.0, p1 = 0.0, p2 = 0.0, l0 = 0.0, l1 = 0.0, l2 = 0.0; // P and L
#if LBMIX_INTERNAL_LANES
      // P and L per lane of 8 consecutive cells of a run, over all the sphere's runs: one horizontal
      // sum per sphere (a simd reduction per run spent more on its start and end than on the cells).
      using detail::Oct;
      Oct P0 = Oct::zero(), P1 = P0, P2 = P0, L0 = P0, L1 = P0, L2 = P0;
      const Oct lane = Oct::index();
#endif
      const double* vel[3] = {lat.velocity(0), lat.velocity(1), lat.velocity(2)};
      // Over the support's runs (which hold every cell with phi > 0), in z, y, x order as a box would.
      // Only the part of a run within a + 1/2 of the centre (plus a cell each side) can have
      // phi > 0: the cells whose terms are summed (those of phi = 0 among them add zero).
      const double reach = a + 0.5;
      const bool wraps_x = s.box.periodic[0] && sb[1] - sb[0] + 1 >= n[0];
      const std::size_t k_end = s.supports.run_begin[i + 1];
      const std::uint32_t unbx = std::uint32_t(nbx), unby = std::uint32_t(nby);
      std::uint32_t row_start = 0; // the block row (ly, lz) begins at this block index
      int ly = 0, lz = 0;
      for (std::size_t k = s.supports.run_begin[i]; k < k_end; ++k) {
        const auto& run = s.supports.runs[k];
        // The velocity lines of a run a few runs ahead: short scattered runs leave the hardware
        // prefetchers nothing to follow (speed only).
        if (k + 4 < k_end)
          for (int ax = 0; ax < 3; ++ax) {
            const double* v = vel[ax] + s.supports.runs[k + 4].cell;
            __builtin_prefetch(v, 0);
            __builtin_prefetch(v + s.supports.runs[k + 4].count - 1, 0);
          }
        // The run's block row (ly, lz): the runs come in block order, so the row is found by
        // stepping on from the last run's (a division where they would not).
        if (run.offset < row_start) {
          row_start = run.offset - run.offset % unbx;
          ly = int((run.offset / unbx) % unby);
          lz = int(run.offset / (unbx * unby));
        }
        while (run.offset >= row_start + unbx) {
          row_start += unbx;
          if (++ly == nby) {
            ly = 0;
            ++lz;
          }
        }
        const int lx0 = int(run.offset - row_start);
        // The offsets along y and z hold for the whole run (the minimum image as for a cell).
        double ry = sb[2] + ly - c[1], rz = sb[4] + lz - c[2];
        if (s.box.periodic[1] && std::abs(ry) > 0.5 * n[1])
          ry -= n[1] * std::round(ry / n[1]);
        if (s.box.periodic[2] && std::abs(rz) > 0.5 * n[2])
          rz -= n[2] * std::round(rz / n[2]);
        std::uint32_t q0 = 0, q1 = run.count;
        if (!wraps_x) {
          const double room = reach * reach - ry * ry - rz * rz;
          if (room <= 0.0)
            continue;
          const double h = std::sqrt(room), x0 = double(sb[0] + lx0);
          q0 = std::uint32_t(std::clamp(std::floor(c[0] - h - x0) - 1.0, 0.0, double(run.count)));
          q1 = std::uint32_t(std::clamp(std::ceil(c[0] + h - x0) + 2.0, 0.0, double(run.count)));
        }
        if (q0 >= q1)
          continue;
        const double ryz2 = ry * ry + rz * rz;
        // Per cell: phi, then phi u into P and phi (r x u) into L. Along x the offset grows with q,
        // so a run needs the minimum image only if one of its ends does: the runs of a box that
        // spans the periodic x axis (clamped to [0, n), so |rx| < n: the image is rx -/+ n).
        const double* vx = vel[0] + run.cell;
        const double* vy = vel[1] + run.cell;
        const double* vz = vel[2] + run.cell;
        const double rx0 = double(sb[0] + lx0) - c[0], half_x = 0.5 * n[0];
        const bool image_x =
            s.box.periodic[0] && (std::abs(rx0 + q0) > half_x || std::abs(rx0 + (q1 - 1)) > half_x);
#if LBMIX_INTERNAL_LANES
        if (!image_x) {
          // 8 cells at a time into the sphere's vector sums; the lanes past the run's end masked
          // (loads of 0, phi 0).
          const Oct vry = Oct::all(ry), vrz = Oct::all(rz), vryz2 = Oct::all(ryz2), vreach = Oct::all(reach);
          for (std::uint32_t q = q0; q < q1; q += 8) {
            const std::uint32_t left = q1 - q;
            const unsigned k = left >= 8 ? 0xFFu : (1u << left) - 1u;
            const Oct ux = Oct::load(k, vx + q), uy = Oct::load(k, vy + q), uz = Oct::load(k, vz + q);
            const Oct rx = Oct::all(rx0 + q) + lane;
            detail::add_internal_chunk(k, rx, vry, vrz, vryz2, vreach, ux, uy, uz, P0, P1, P2, L0, L1, L2);
          }
          continue;
        }
#endif
        for (std::uint32_t q = q0; q < q1; ++q) {
          double rx = rx0 + q;
          if (image_x && std::abs(rx) > half_x)
            rx -= std::copysign(double(n[0]), rx);
          const double phi = std::clamp(a + 0.5 - std::sqrt(rx * rx + ryz2), 0.0, 1.0);
          p0 += phi * vx[q];
          p1 += phi * vy[q];
          p2 += phi * vz[q];
          l0 += phi * (ry * vz[q] - rz * vy[q]);
          l1 += phi * (rz * vx[q] - rx * vz[q]);
          l2 += phi * (rx * vy[q] - ry * vx[q]);
        }
      }
#if LBMIX_INTERNAL_LANES
      // The lanes' sums, then the cells summed one by one (runs with a periodic image): a fixed
      // order, the same for any thread count and for the AVX-512 and AVX2 builds.
      p0 = P0.sum() + p0;
      p1 = P1.sum() + p1;
      p2 = P2.sum() + p2;
      l0 = L0.sum() + l0;
      l1 = L1.sum() + l1;
      l2 = L2.sum() + l2;
#endif
      s.internal_p[i] = Eigen::Vector3d(p0, p1, p2);
      s.internal_l[i] = Eigen::Vector3d(l0, l1, l2);
    }
    if (!s.have_internal) { // first step: no earlier value, no correction
      s.prev_internal_p = s.internal_p;
      s.prev_internal_l = s.internal_l;
      s.have_internal = true;
    }
  }

  StageInfo info_{"body_loads", "ibm",
                  "the spheres' loads, the other bodies' marker forces and positions, velocity in the "
                  "supports, body poses",
                  "force and torque per body and per sphere, internal-fluid momentum P, L of the spheres"};
};

// ---------------------------------------------------------------------------------------------
class ParticleStage final : public Stage {
public:
  explicit ParticleStage(const SystemState& s) {
    particles::EventConfig ec;
    ec.model = s.config.collision;
    events_ = std::make_unique<particles::HardSphereEvents>(s.box, ec);
    // Lubrication: every contact implicit (particles/implicit_lubrication.hpp). a0 of s0 and s1 is the
    // reference radius, or the smallest sphere radius (the paper's base radius a0) when it is 0.
    const auto& cfg = s.config;
    particles::NearContactParams np = cfg.lubrication_exact; // the exact model's constants
    np.model = cfg.lubrication_model;
    np.viscosity = s.viscosity(); // mu = rho nu with rho_f = 1
    np.s0_over_a = cfg.lubrication_s0_over_a;
    np.s1_over_a = cfg.lubrication_s1_over_a;
    np.reference_radius = cfg.lubrication_reference_radius > 0.0 ? cfg.lubrication_reference_radius
                          : s.spheres.size() > 0                 ? s.spheres.min_radius()
                                                                 : 0.0;
    np.grid_spacing = 1.0;                          // dx
    np.diffusion_length = std::sqrt(s.viscosity()); // sqrt(nu dt), dt = 1
    np.walls = true;
    try {
      lubrication_ = std::make_unique<particles::ImplicitLubrication>(np);
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
  }
  const StageInfo& info() const override { return info_; }

  void run(SystemState& s, StepReport& rep) override {
    const std::size_t n = s.spheres.size();
    if (n == 0)
      return;
    const auto& cfg = s.config;
    const double dt = 1.0, rho_f = 1.0;
    // Velocity update of the free spheres (particles/velocity_update.hpp) with the IB force and
    // torque; fixed and driven spheres (not mobile) keep their prescribed velocity. The history
    // U^{n-1}, W^{n-1} lives in the state (checkpointed); it is lent to the kernel by swapping.
    particles::PreviousVelocities previous;
    previous.velocity.swap(s.prev_velocity);
    previous.angular_velocity.swap(s.prev_omega);
    if (cfg.integrator == ParticleIntegrator::InternalMomentum) {
      internal_dp_.resize(n);
      internal_dl_.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        internal_dp_[i] = s.internal_p[i] - s.prev_internal_p[i];
        internal_dl_[i] = s.internal_l[i] - s.prev_internal_l[i];
      }
      particles::internal_momentum_update(s.spheres, dt, rho_f, cfg.gravity, s.ib_force, s.ib_torque,
                                          internal_dp_, internal_dl_, previous);
    } else if (cfg.integrator == ParticleIntegrator::SplitDerivative) {
      particles::split_derivative_update(s.spheres, dt, rho_f, cfg.gravity, s.ib_force, s.ib_torque,
                                         previous);
    } else {
      particles::rigid_internal_fluid_update(s.spheres, dt, rho_f, cfg.gravity, s.ib_force, s.ib_torque,
                                             previous);
    }
    previous.velocity.swap(s.prev_velocity);
    previous.angular_velocity.swap(s.prev_omega);
    // Lubrication, sphere-wall and sphere-sphere, backward Euler after the update (on the velocity the
    // spheres are about to move with); the force is recorded for fixed and driven spheres too.
    std::fill(s.lub_force.begin(), s.lub_force.end(), Eigen::Vector3d::Zero());
    if (cfg.lubrication)
      lubrication_->apply(s.spheres, s.box, dt, s.lub_force);
    for (std::size_t i = 0; i < n; ++i)
      if (!s.spheres.velocity[i].allFinite() || !s.spheres.angular_velocity[i].allFinite())
        throw NumericalError(fmt::format("sphere {} has a non-finite velocity at step {} (instability)",
                                         s.sphere_id[i], s.step));
    rep.events = events_->advance_with_collisions(s.spheres, dt);
    rep.contact = {};
    for (auto& cb : s.contacts) {
      const auto st = cb.contact.apply(
          s.spheres, [&](const Eigen::Vector3d& x) { return cb.surface(s.bodies, cb.body, x); });
      rep.contact.new_contacts += st.new_contacts;
      rep.contact.reversals += st.reversals;
      rep.contact.in_contact += st.in_contact;
      rep.contact.max_overlap_over_radius =
          std::max(rep.contact.max_overlap_over_radius, st.max_overlap_over_radius);
    }
  }

  void save(CheckpointWriter& w, const std::string& prefix) const override {
    w.write<double>(prefix + "last_event_times", events_->last_event_times());
  }
  void load(const CheckpointReader& r, const std::string& prefix) override {
    events_->set_last_event_times(r.read<double>(prefix + "last_event_times"));
  }

private:
  std::unique_ptr<particles::HardSphereEvents> events_;
  std::unique_ptr<particles::ImplicitLubrication> lubrication_;
  std::vector<Eigen::Vector3d> internal_dp_, internal_dl_; // P^n - P^{n-1}, L^n - L^{n-1} (scratch)
  StageInfo info_{"particles", "particles",
                  "sphere state, IB loads, internal momenta, gravity, contact bodies' poses",
                  "sphere velocities and positions (velocity update, implicit lubrication of every "
                  "sphere-wall and sphere-sphere contact, hard-sphere events, body contacts), previous "
                  "velocities, lubrication force (reaction on fixed and driven spheres), contact states"};
};

// ---------------------------------------------------------------------------------------------
class BodyKinematicsStage final : public Stage {
public:
  const StageInfo& info() const override { return info_; }
  void run(SystemState& s, StepReport&) override { update_body_poses(s, s.step + 1); }

private:
  StageInfo info_{"body_kinematics", "ibm", "sphere state, prescribed body motions, time",
                  "body poses and velocities at the end of the step"};
};

} // namespace

std::unique_ptr<Stage> make_fluid_stage() {
  return std::make_unique<FluidStage>();
}
std::unique_ptr<Stage> make_ib_forcing_stage() {
  return std::make_unique<IbForcingStage>();
}
std::unique_ptr<Stage> make_body_loads_stage() {
  return std::make_unique<BodyLoadsStage>();
}
std::unique_ptr<Stage> make_particle_stage(const SystemState& state) {
  return std::make_unique<ParticleStage>(state);
}
std::unique_ptr<Stage> make_body_kinematics_stage() {
  return std::make_unique<BodyKinematicsStage>();
}

TimeStep make_coupled_step(const SystemState& state) {
  TimeStep t;
  t.add(make_fluid_stage());
  t.add(make_ib_forcing_stage());
  t.add(make_body_loads_stage());
  t.add(make_particle_stage(state));
  t.add(make_body_kinematics_stage());
  return t;
}

} // namespace lbmix::coupling
