#pragma once
// The fluid's worker pool for the library's other steps (internal to ctcr::fluid; the
// wall film uses it).

#include <cstdint>
#include <functional>

namespace ctcr::fluid {
class FluidModel;
struct FluidState;
}  // namespace ctcr::fluid

namespace ctcr::fluid::detail {

/// Calls fn(i0, i1) over [0, n) in fixed chunks, on the state's workers (the model's
/// thread_count). The chunks do not depend on the thread count, so a loop whose chunks
/// write only their own indices gives the same results for any count.
void ParallelFor(const FluidModel& model, FluidState& state, int64_t n,
                 const std::function<void(int64_t i0, int64_t i1)>& fn);

}  // namespace ctcr::fluid::detail
