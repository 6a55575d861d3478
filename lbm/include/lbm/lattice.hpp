#pragma once
// A D3Q19 lattice-Boltzmann fluid on a box of nx*ny*nz nodes.
//
// Storage: populations as one array per direction (structure of arrays), updated in place with
// the AA pattern (Bailey et al. 2009): even steps read and write one cell's own slots (the
// post-collision value of direction i goes to slot opposite(i)); odd steps read from and write to
// the neighbours. A step is one fused collide-and-stream over the whole box, so the populations
// cost 19*sizeof(Real) bytes per cell, half of the two-array scheme, and each step moves the
// minimal 2*19*sizeof(Real) bytes per cell.
//
// Geometry: node (x,y,z) sits at position (x,y,z); idx = x + nx*(y + ny*z). A wall face is a
// half-way bounce-back plane at -1/2 or n-1/2.
//
// Force: a force density per cell (three arrays), applied with Guo et al. (2002) forcing, so the
// velocity is u = (sum_i c_i f_i + F/2)/rho. Units are lattice units: dx = dt = 1, rho_0 = 1.
#include "lbm/aligned_buffer.hpp"
#include "lbm/config.hpp"
#include "lbm/d3q19.hpp"
#include "lbm/prefetch_tuner.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace lbmix::lbm {

template <class Real>
struct Macroscopic {
  Real rho;
  std::array<Real, 3> u;
};

template <class Real>
class Lattice {
public:
  explicit Lattice(const LatticeConfig& cfg); // validates cfg; throws std::invalid_argument

  const LatticeConfig& config() const { return cfg_; }
  // The software prefetch distance (bytes) the next step of this parity (0: even time, 1: odd)
  // takes: the configured one, or the tuner's (prefetch_tuner(), null for a fixed distance).
  int prefetch_bytes(int parity) const {
    const PrefetchTuner* t = prefetch_tuner();
    return t ? t->distance(parity) : cfg_.prefetch_bytes;
  }
  // The distance this parity settled on: the last tuning round's choice (the one being tuned
  // until a round has ended), or the configured one. What reports name.
  int prefetch_bytes_chosen(int parity) const {
    const PrefetchTuner* t = prefetch_tuner();
    return t && t->chosen(parity) >= 0 ? t->chosen(parity) : prefetch_bytes(parity);
  }
  const PrefetchTuner* prefetch_tuner() const {
    return cfg_.prefetch_bytes == prefetch_auto ? &prefetch_tuner_ : nullptr;
  }
  std::array<int, 3> size() const { return cfg_.size; }
  std::size_t cells() const { return n_; }
  std::size_t index(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           nx_ * (static_cast<std::size_t>(y) + ny_ * static_cast<std::size_t>(z));
  }
  // Steps done so far. Parity decides where the populations are stored (AA pattern).
  long long time() const { return time_; }

  // Sets every cell to the equilibrium of the given density and velocity (the velocity is the
  // physical one, so with a force field present the populations carry u - F/(2 rho)).
  // Only allowed at even time (before the first step, or after an even number of steps).
  template <class Fn> // Fn(x, y, z) -> Macroscopic<Real>
  void initialise(Fn&& fn);

  // One fused collide-and-stream step, using the current force field.
  void step();

  // What step(sample) computes besides the step: at the cells whose mask byte is non-zero, the
  // velocity (sum c f + w F)/rho of the populations after the step, with F = `force` there (the
  // force density those cells will hold when it is used: the caller's promise), written into
  // velocity(). Bit for bit what step() and then compute_macroscopic(nullptr, velocity..., mask, w)
  // give with the force field equal to `force` at the masked cells; but each z plane is sampled as
  // soon as the step has finished the planes on both sides of it, while they are still in cache
  // (each thread walks its own block of planes; the planes at the blocks' ends after a barrier).
  //
  // `bits` selects the sampled cells: those whose mask byte has one of them set (all: non-zero).
  // With `reset` (the same mask, writable; a lattice with a force field), the step also consumes a
  // force field that holds for one step only: at the cells whose byte has kResetBit set it sets the
  // force density to `force` once the collision there has used it, and clears the bit (each row
  // right after its collision, while its lines are in cache). The bits are the same as those of
  // step(sample) and then that reset.
  //
  // With `whole_chunks` the cells that are not sampled may be written too: a row's sampled cells
  // are computed in chunks of 8 consecutive cells, and each chunk's velocity is stored whole, the
  // cells outside the selection with their own velocity (the value compute_macroscopic gives them,
  // with F = `force`), instead of reading the old values back to keep them: for a caller that reads
  // the velocity at the sampled cells only, where the velocity array is not in cache (the coupling's
  // u*: in the dense box its fluid stage up to 0.3 ms less a step, in some spells of the machine
  // equal). Only the cells of the sampled cells' rows are written, by the thread that steps the row.
  static constexpr std::uint8_t kResetBit = 2;
  struct VelocitySample {
    const std::uint8_t* mask = nullptr;
    std::array<double, 3> force{0.0, 0.0, 0.0};
    double force_weight = 0.5;
    std::uint8_t bits = 0xFF;
    std::uint8_t* reset = nullptr;
    bool whole_chunks = false;
  };
  void step(const VelocitySample& sample);

  // Current populations of one cell (after streaming, as a step would read them), and their
  // density and velocity including the half-force term.
  void populations(std::size_t idx, Real (&f)[d3q19::Q]) const;
  void set_populations(std::size_t idx, const Real (&f)[d3q19::Q]); // even time only
  Macroscopic<Real> macroscopic(std::size_t idx) const;
  // Writes the current density (may be null) and velocity of every cell of the box
  // [lo, hi) into rho/ux/uy/uz (full-size arrays).
  void compute_macroscopic(Real* rho, Real* ux, Real* uy, Real* uz, std::array<int, 3> lo,
                           std::array<int, 3> hi) const;
  void compute_macroscopic(Real* rho, Real* ux, Real* uy, Real* uz) const {
    compute_macroscopic(rho, ux, uy, uz, {0, 0, 0}, cfg_.size);
  }
  // The same at the cells whose mask entry (one byte per cell) is non-zero; the others keep their
  // values (read and written back unchanged in chunks of 8 cells: not for arrays another thread
  // writes meanwhile). With force_weight w the velocity is (sum c f + w F)/rho: w = 1/2 is the
  // velocity of the next collision, w = 1 the velocity after it (its post-collision momentum; Guo
  // adds all of F).
  void compute_macroscopic(Real* rho, Real* ux, Real* uy, Real* uz, const std::uint8_t* mask,
                           double force_weight = 0.5) const;

  // Fields. velocity(a): the velocity of the last collision if store_velocity, else whatever
  // compute_macroscopic last wrote there. force(a): the force density used by the next step (if
  // with_force); step() keeps it, it is not cleared.
  Real* velocity(int axis) { return velocity_[axis].data(); }
  const Real* velocity(int axis) const { return velocity_[axis].data(); }
  Real* force(int axis) { return force_[axis].data(); }
  const Real* force(int axis) const { return force_[axis].data(); }
  void fill_force(std::array<double, 3> value);

  // Sum of all populations (total mass), summed in a thread-count independent order.
  double total_mass() const;
  // Sum over cells of rho u^2 / 2, from the current populations.
  double kinetic_energy() const;
  // Sum over cells of rho u (u including the half force), thread-count independent.
  std::array<double, 3> total_momentum() const;

  // Checkpoint access (bitwise restart): the stored array of population slot `slot` (cells()
  // values, AA layout at the current parity, so meaningful together with time()), and setting
  // the step count that stored arrays belong to after writing them back.
  Real* storage(int slot) { return f_.data() + static_cast<std::size_t>(slot) * stride_; }
  const Real* storage(int slot) const { return f_.data() + static_cast<std::size_t>(slot) * stride_; }
  void set_time(long long t) { time_ = t; }

  // Bytes this lattice allocated, and the bytes per cell a configuration needs.
  std::size_t memory_bytes() const;
  static double bytes_per_cell(const LatticeConfig& cfg);
  // Elements from one direction array to the next for `cells` cells: rounded up to a cache line,
  // plus 192 bytes, so the 19 arrays start at 19 different offsets modulo 4 KiB (no L1 set or
  // 4K-aliasing conflicts between the streams of one row).
  static std::size_t population_stride(std::size_t cells);

private:
  void first_touch();
  void step_impl(const VelocitySample* sample);
  template <class Op, bool Force, bool StoreU>
  void run_step(const VelocitySample* sample, int prefetch_bytes);
  // populations() at the given parity of the step count (even: after an even number of steps).
  void populations_at(std::size_t idx, Real (&f)[d3q19::Q], bool even) const;
  // sample_row over every row, in parallel.
  void sample_all(bool even, const std::uint8_t* mask, std::uint8_t bits, double force_weight,
                  const std::array<double, 3>* const_force, Real* rho, Real* ux, Real* uy, Real* uz,
                  bool whole_chunks = false) const;
  // The masked velocity of compute_macroscopic over row (y, z) (the cells whose mask byte has one
  // of `bits`), at parity `even`, with the force density of the field (const_force null) or the
  // constant *const_force; with whole_chunks, VelocitySample::whole_chunks' stores.
  void sample_row(int y, int z, bool even, const std::uint8_t* mask, std::uint8_t bits, double force_weight,
                  const std::array<double, 3>* const_force, Real* rho, Real* ux, Real* uy, Real* uz,
                  bool whole_chunks = false) const;

  LatticeConfig cfg_;
  std::size_t nx_, ny_, nz_, n_;
  std::size_t stride_; // distance between two direction arrays (padded)
  // Odd-time links of a cell relative to its index, per class of cell (x, y, z each: first,
  // interior, last; index cx + 3 cy + 9 cz): where the neighbour step reads and writes each
  // population, with the wall terms. Empty for lattices thinner than 3 cells along an axis.
  struct CellLinks {
    std::ptrdiff_t read[d3q19::Q], write[d3q19::Q];
    Real read_add[d3q19::Q], write_add[d3q19::Q];
    bool shift = false; // any wall term (a moving wall's link)
    // write[i] == read[opposite(i)] for every i (no wall terms): each array's one location is
    // addressed through the reads' offsets alone (collide_segment)
    bool paired = false;
  };
  std::vector<CellLinks> links_;
  // The classes of row (y, z): the first of its three (x first, interior, last) in links_.
  std::size_t row_links(int y, int z) const {
    auto cls = [](std::size_t v, std::size_t n) { return v == 0 ? 0 : v + 1 == n ? 2 : 1; };
    return 3 * cls(std::size_t(y), ny_) + 9 * cls(std::size_t(z), nz_);
  }
  AlignedBuffer<Real> f_;
  std::array<AlignedBuffer<Real>, 3> velocity_;
  std::array<AlignedBuffer<Real>, 3> force_;
  long long time_ = 0;
  PrefetchTuner prefetch_tuner_; // used where cfg_.prefetch_bytes is prefetch_auto
  // Sampled steps: each z plane's share of the step's time (a running mean, 1 on average), which
  // balances the threads' blocks of planes; scratch for the partition.
  std::vector<double> plane_seconds_, plane_cost_, plane_took_;
  std::vector<int> plane_block_;
};

template <class Real>
template <class Fn>
void Lattice<Real>::initialise(Fn&& fn) {
  const auto [nx, ny, nz] = cfg_.size;
#pragma omp parallel for collapse(2) schedule(static)
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        const std::size_t idx = index(x, y, z);
        Macroscopic<Real> m = fn(x, y, z);
        std::array<double, 3> u{double(m.u[0]), double(m.u[1]), double(m.u[2])};
        if (cfg_.with_force)
          for (int a = 0; a < 3; ++a)
            u[a] -= 0.5 * double(force_[a][idx]) / double(m.rho);
        const double usq = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        Real f[d3q19::Q];
        for (int i = 0; i < d3q19::Q; ++i) {
          const double cu = d3q19::c[i][0] * u[0] + d3q19::c[i][1] * u[1] + d3q19::c[i][2] * u[2];
          f[i] = Real(d3q19::w[i] * double(m.rho) * (1.0 + 3.0 * cu + 4.5 * cu * cu - 1.5 * usq));
        }
        set_populations(idx, f);
      }
}

extern template class Lattice<float>;
extern template class Lattice<double>;

} // namespace lbmix::lbm
