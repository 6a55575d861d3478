#pragma once
// Multi-direct forcing of one body on a dense block of the grid (the per-sphere "local block" of
// the coupled step): the body's support box is copied into a small dense block that stays in cache
// for all sweeps, the marker stencils are computed once, and the block is written back once.
//
// The algorithm is direct_forcing's (direct_forcing.hpp; Breugem 2012), restricted to the body's
// markers [first, last): per sweep, U_l = sum w u (interpolation), dF_l = (U_target,l - U_l)/response,
// F_l += dF_l and u += response S dF (spreading with the same weights), until max_iterations sweeps
// or the body's largest no-slip error is below tolerance; then, if asked, a last interpolation
// measures the remaining error. The block holds the velocity only: the force density the sweeps add,
// f += S F, is response^-1 times the change of the velocity they made, which the scatter adds to the
// grid's force (the same sum as spreading F, round-off apart, without a spreading pass or a copy
// of the force in the block). The weights are those of axis_stencil (walls
// renormalised, periodic axes wrapped), so interpolation and spreading stay adjoint. Markers are
// spread in index order, so the block's result does not depend on anything but its inputs.
//
// Used by the coupling for the spheres, each on its own block, in parallel: a sphere waits only for
// the spheres before it (in an order by a 2 x 2 x 2 colouring of positions) whose supports overlap
// its own (coupling/src/step/stages.cpp), each sphere's block serially; and, before them, for all
// the other bodies' markers (the impeller) together on one block of their stencils' box.
#include "ibm/direct_forcing.hpp"
#include "ibm/grid_view.hpp"
#include "ibm/kernel.hpp"
#include "ibm/markers.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace lbmix::ibm {

// A run of `count` cells that are contiguous both in the grid (from cell index `cell`) and in a
// block (from block index `offset`): the part of a block row that a body's support covers.
struct BlockRun {
  std::size_t cell = 0;
  std::uint32_t offset = 0;
  std::uint32_t count = 0;
};

// Allocates on 64-byte boundaries: a block's nodes (32 bytes each) then never straddle cache lines.
template <class T>
struct LineAlignedAllocator {
  using value_type = T;
  LineAlignedAllocator() = default;
  template <class U>
  LineAlignedAllocator(const LineAlignedAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const LineAlignedAllocator<U>&) const {
    return true;
  }
};

// A dense box of nodes lo .. lo + n - 1 per axis (lo unwrapped: on a periodic axis the box may cross
// the faces, or span the whole axis from lo = 0; on a wall axis it lies in [0, grid n)), with a copy of the
// velocity there; x fastest, the three components of a node interleaved with a fourth zero
// (u[4 k + a], k the block index): one 4-wide vector per node for the sweeps.
struct GridBlock {
  std::array<int, 3> lo{0, 0, 0};
  std::array<int, 3> n{0, 0, 0};
  std::vector<double, LineAlignedAllocator<double>> u;
  double response = 1.0; // the last block_direct_forcing's (ForcingConfig::response), for the scatter
  std::size_t size() const { return std::size_t(n[0]) * std::size_t(n[1]) * std::size_t(n[2]); }
  // Sets lo and n and sizes the array to at least 4 size() (never shrinks it: no allocation and no
  // clearing once large enough; a growth leaves a quarter more room).
  void reshape(const std::array<int, 3>& lo_, const std::array<int, 3>& n_);
  // The same for a box given as lo, hi per axis (support_box's form).
  void reshape(const std::array<int, 6>& box);
  // gather copies the grid's velocity in the box into the block (wrapping periodic axes); scatter
  // adds (u_block - u_grid)/response to the grid's force and then copies the block's velocity into
  // the grid: after a block_direct_forcing between them (which sets `response`), with the grid's
  // velocity in the box left as gathered, the forcing's f += S F and u += response S F. Pre: the
  // box within the grid on wall axes.
  template <class Real>
  void gather(const GridView<Real>& g);
  template <class Real>
  void scatter(const GridView<Real>& g) const;
  // The same over the given runs only (the support of a body inside its box, which holds every
  // node its forcing can change).
  template <class Real>
  void gather(const GridView<Real>& g, const BlockRun* runs, std::size_t n_runs);
  template <class Real>
  void scatter(const GridView<Real>& g, const BlockRun* runs, std::size_t n_runs) const;
};

// A sphere's support (the coupling's IbSupportCells) around `centre`: the nodes within
// `ball_radius` of it, and, for a surface_radius > 0, the nodes x whose cube [x - reach, x + reach]^3 reaches
// within surface_radius of it (the sum of that ball and the cube: every node within `reach` per axis of a
// point of the ball, the markers' sphere included). Per row both are chords about the centre, so
// their union is the longer.
struct SupportShape {
  std::array<double, 3> centre{0.0, 0.0, 0.0};
  double ball_radius = 0.0;
  double surface_radius = 0.0;
  double reach = 0.0;
};

// An unwrapped box (lo, hi per axis) clamped to the lattice on a wall axis, and made the whole axis
// [0, n) on a periodic axis it would cover at least once (support_runs and the block forcing take
// such a box as starting at 0).
std::array<int, 6> clamp_box(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                             std::array<int, 6> box);

// The support box of a sphere at `centre`: [floor(c - r), ceil(c + r)] per axis, clamped
// (clamp_box).
std::array<int, 6> support_box(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                               const std::array<double, 3>& centre, double r);

// Appends the row runs of `shape` inside `box` to `out` (the coupling's IbSupports), in z, y, x
// order; distances by the minimum image along a periodic axis the box spans whole.
void support_runs(const std::array<int, 3>& n, const std::array<bool, 3>& periodic,
                  const std::array<int, 6>& box, const SupportShape& shape, std::vector<BlockRun>& out);

struct BlockForcingResult {
  int iterations = 0;      // sweeps done
  double max_error = 0;    // largest |U_target - U_interp| of the body's markers after the last sweep
  double sum_sq_error = 0; // their sum of squares (for an rms over several bodies)
};

// Scratch of block_direct_forcing (one per thread; reused without allocation).
struct BlockForcingScratch {
  std::vector<double> w;              // 3 axes x width weights per marker (the general ones only)
  std::vector<int> lo;                // per axis and marker, the first node of the unbounded lattice
  std::vector<double> wv;             // per axis, weight and marker: the unbounded lattice's weights
  std::vector<double> w3;             // per marker: width^2 row weights and width x weights (or width^3)
  std::vector<std::uint32_t> i3;      // per marker: width^2 row starts (or width^3 block indices)
  std::vector<std::uint32_t> general; // the markers whose rows need the general construction
  std::vector<double> gv;             // per marker: its spreading vector (x, y, z, 0) of a sweep
};

// Pre: every marker's stencil lies inside the block (the coupling's support box: the body, the
// kernel's half width and one node), `grid` the whole grid's extent and periodicity (for the
// stencils), spacing as in the grid view.
BlockForcingResult block_direct_forcing(const std::array<int, 3>& grid_n, const std::array<bool, 3>& periodic,
                                        double spacing, Kernel kernel, GridBlock& block, MarkerSet& m,
                                        std::size_t first, std::size_t last, const ForcingConfig& cfg,
                                        BlockForcingScratch& scratch);

extern template void GridBlock::gather<double>(const GridView<double>&);
extern template void GridBlock::gather<float>(const GridView<float>&);
extern template void GridBlock::scatter<double>(const GridView<double>&) const;
extern template void GridBlock::scatter<float>(const GridView<float>&) const;
extern template void GridBlock::gather<double>(const GridView<double>&, const BlockRun*, std::size_t);
extern template void GridBlock::gather<float>(const GridView<float>&, const BlockRun*, std::size_t);
extern template void GridBlock::scatter<double>(const GridView<double>&, const BlockRun*, std::size_t) const;
extern template void GridBlock::scatter<float>(const GridView<float>&, const BlockRun*, std::size_t) const;

} // namespace lbmix::ibm
