#pragma once
// What a restart may change. A checkpoint stores a fingerprint of everything its state
// depends on: every key of the resolved case except those that are safe to change when
// continuing from it (see the README, "Restarting"):
//   - stages the checkpoint has not begun (they may be changed, added or removed),
//   - output intervals and checkpoint flags of every stage (record_every, vtk_every,
//     slice_every, checkpoint),
//   - the watchdogs (time.max_overlap_ratio, time.watchdog_every, fluid.check_every),
//   - the fluid section while the checkpoint holds no fluid yet.
// The thread count is not a case key: any count gives the same bits.
#include "core/checkpoint.hpp"

#include <map>
#include <string>

namespace softsand::app {

using Fingerprint = std::map<std::string, std::string>;  // key path ("materials.0.density") -> value

// The fingerprint of a resolved case (YAML text) for a checkpoint that continues with
// stage `next_stage` (`stage_active`: in the middle of it) and holds a fluid or not.
Fingerprint state_fingerprint(const std::string& resolved_yaml, std::size_t next_stage, bool stage_active,
                              bool fluid_built);

// Stores the fingerprint of `resolved_yaml` in `ck` (after the scene and the stage index
// were put in).
void put_fingerprint(Checkpoint& ck, const std::string& resolved_yaml);

// Refuses (InputError naming `ck_file` and every differing key with both values) a case
// whose fingerprint differs from the checkpoint's.
void check_fingerprint(const Checkpoint& ck, const std::string& ck_file, const std::string& resolved_yaml);

}  // namespace softsand::app
