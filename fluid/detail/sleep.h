#pragma once
// Sleep (internal to ctcr::fluid; sleep.cpp): the pool held still while nothing stirs it.

#include "fluid/fluid.h"

namespace ctcr::fluid::detail {

/// Whether anything but gravity could move the pool this step: a capsule or a sink's
/// draw in reach of the particles' box, an emitting source, a body that moved or moves,
/// particles fading out, or no step before this one to compare with.
bool Disturbed(const FluidModel& model, const FluidState& s, const StepInputs& in);

/// A sleeping step: time passes, the poses are remembered, nothing moves.
StepResult HoldStill(const FluidModel& model, FluidState& s, const StepInputs& in);

/// After a stepped world step: an unstirred pool that stayed still long enough falls asleep.
void MaybeFallAsleep(const FluidParams& p, FluidState& s, const StepResult& r, bool disturbed,
                     double dt_s);

}  // namespace ctcr::fluid::detail
