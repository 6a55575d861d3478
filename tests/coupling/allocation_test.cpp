// The coupled step allocates nothing once its buffers have grown (no allocation inside the step):
// every C++ allocation of the process is counted (operator new replaced, in this test binary
// alone). A case with what a step does -- spheres pressed onto a wall and onto each other
// (hard-sphere events, lubrication), spheres across the periodic faces, a rotating paddle on its
// own block, 2 threads where the machine has them -- runs 10 steps, is checkpointed, runs 20 more,
// is restored from the checkpoint and runs the same 20 steps again: the buffers have then grown to
// what those steps need (a step's vectors keep their capacity), so any allocation there is one the
// step makes every time. The C library's allocations (OpenMP's runtime) are not counted.
#include "coupling/io/checkpoint.hpp"
#include "coupling/step/stages.hpp"
#include "coupling/step/state_checkpoint.hpp"

#include "test_dir.hpp"

#include <atomic>
#include <cstdlib>
#include <gtest/gtest.h>
#include <new>
#include <omp.h>
#include <vector>

namespace {
std::atomic<long long> g_allocations{0};
} // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1))
    return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t al) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(al);
  if (void* p = std::aligned_alloc(a, (n + a - 1) / a * a))
    return p;
  throw std::bad_alloc();
}
// The array and nothrow forms are the library's, which call these.
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}

namespace lbmix::coupling {
namespace {

TEST(CoupledStep, AllocatesNothingOnceItsBuffersHaveGrown) {
  SuspensionConfig c;
  c.lattice.size = {48, 48, 40}; // above the lattice's threading threshold, 10 planes a thread
  c.lattice.boundaries = lbm::Boundaries::all_periodic();
  c.lattice.boundaries.faces[lbm::ZMinus].type = lbm::FaceType::Wall;
  c.lattice.boundaries.faces[lbm::ZPlus].type = lbm::FaceType::Wall;
  c.lattice.collision.tau = 0.8;
  c.gravity = {0.0, 0.0, -1e-3}; // strong: the spheres reach the wall and each other in a few steps
  std::vector<SphereInit> spheres;
  // A column of three spheres on the bottom wall (at z = -1/2), gaps 0.02 and 0.03 (inside the
  // lubrication range, 0.2 a), moving down: contacts with the wall and between the spheres from
  // step 12 on.
  for (int k = 0; k < 3; ++k) {
    SphereInit sp;
    sp.radius = sp.input_radius = 3.0;
    sp.position = {24.0, 24.0, 2.52 + k * 6.03};
    sp.velocity = {0.0, 0.0, -0.05 * (k + 1)};
    sp.density = 2.0;
    spheres.push_back(sp);
  }
  // Spheres across the periodic faces and scattered, some with overlapping supports.
  for (int k = 0; k < 12; ++k) {
    SphereInit sp;
    sp.radius = sp.input_radius = 3.0;
    sp.position = {1.0 + 11.0 * (k % 4), 47.0 - 13.0 * (k / 4), 26.0 + 1.5 * (k % 3)};
    sp.density = 2.0;
    spheres.push_back(sp);
  }
  BodyInit paddle;
  paddle.name = "paddle";
  for (int k = -8; k <= 8; ++k)
    for (int j = -2; j <= 2; ++j)
      paddle.markers.add({0.5 * j, 0.5 * k, 0.0}, 0.25);
  paddle.kinematics = BodyKinematics::Rotating;
  paddle.centre = {36.0, 12.0, 12.0};
  paddle.angular_velocity = {0.0, 0.0, 0.01};
  const int before = omp_get_max_threads();
  omp_set_num_threads(std::min(2, omp_get_num_procs()));
  auto state = make_state(c, spheres, {paddle});
  auto step = make_coupled_step(state);
  for (int k = 0; k < 10; ++k)
    step.advance(state);
  const test::TempDir dir;
  const auto file = dir.path() / "checkpoint.h5";
  {
    CheckpointWriter w(file);
    save_state(w, state);
    step.save(w);
    w.commit();
  }
  // 20 steps: their hard-sphere events, and the allocations made inside them.
  long long allocations = 0;
  auto run = [&] {
    long long events = 0;
    allocations = 0;
    for (int k = 0; k < 20; ++k) {
      const long long before_step = g_allocations.load();
      step.advance(state);
      allocations += g_allocations.load() - before_step;
      events += (long long)(step.last_report().events.sphere_events + step.last_report().events.wall_events);
    }
    return events;
  };
  run();
  const std::vector<Eigen::Vector3d> first = state.spheres.position;
  {
    const CheckpointReader r(file);
    load_state(r, state);
    step.load(r);
  }
  const long long events = run();
  omp_set_num_threads(before);
  EXPECT_EQ(allocations, 0) << "allocations in 20 coupled steps that the same step object had run before";
  EXPECT_GT(events, 10) << "the case is meant to have collisions in the counted steps";
  EXPECT_EQ(first, state.spheres.position) << "the steps after the restore are meant to be the same steps";
}

} // namespace
} // namespace lbmix::coupling
