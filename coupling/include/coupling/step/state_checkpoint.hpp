#pragma once
// Saving and restoring a SystemState in a checkpoint (io/checkpoint.hpp), bit for bit: the
// populations as stored (AA layout) with the lattice's step count (its parity), the force density
// field the next collision uses, the spheres (position, velocity, angular velocity, radius,
// density, type, mobility, motion, input radius, id), what the velocity update remembers (U^{n-1},
// W^{n-1}, P and L of this and the last step), the last loads, the IB supports of the last step
// (where the next step resets the force), the contact states, and the step counter. Body poses are
// not stored: they follow from the spheres and from the time (update_body_poses).
//
// load_state() restores into a state built by make_state() from the same case (the fluid allocated,
// the same spheres and bodies): it throws InputError if the checkpoint's sizes do not match it.
#include "coupling/step/system_state.hpp"

namespace lbmix::coupling {

class CheckpointWriter;
class CheckpointReader;

void save_state(CheckpointWriter& w, const SystemState& s);
void load_state(const CheckpointReader& r, SystemState& s);

} // namespace lbmix::coupling
