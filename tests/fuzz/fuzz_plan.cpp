// libFuzzer target over the plan loader (experiments/plan.h): a plan file's bytes in,
// std::invalid_argument or plans out, and nothing else. LoadPlanFile's contract is that
// every bad input throws std::invalid_argument naming the file; any other exception,
// a crash, a leak or undefined behaviour is a bug (tests/fuzz/README.md).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "experiments/plan.h"

namespace {

namespace fs = std::filesystem;

// The input lands in a folder of its own ($TMPDIR, the test's work folder) beside a copy
// of experiments/' plans, so that an `include:` of theirs loads (the including plans of the
// corpus are then as deep as in experiments/) and one of the input itself is a cycle.
const std::string& PlanPath() {
  static const std::string path = [] {
    const fs::path dir = fs::temp_directory_path() / ("ctcr_fuzz_plan." + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path plans = CTCR_FUZZ_PLAN_DIR;
    for (const auto& e : fs::recursive_directory_iterator(plans)) {
      if (!e.is_regular_file() || e.path().extension() != ".yaml") continue;
      const fs::path to = dir / fs::relative(e.path(), plans);
      fs::create_directories(to.parent_path());
      fs::copy_file(e.path(), to, fs::copy_options::overwrite_existing);
    }
    return (dir / "fuzz_input.yaml").string();
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = PlanPath();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!out) std::abort();  // the fuzzer's own temp folder: not the loader's fault
  }
  try {
    const auto plans = ctcr::experiments::LoadPlanFile(path);
    const auto trials = ctcr::experiments::ExpandTrials(plans);
    // What LoadPlanFile promises of a plan it accepts.
    if (plans.empty() || trials.empty()) std::abort();
    for (const auto& t : trials)
      if (t.spec.trial_id.empty() || t.spec.placement < 0) std::abort();
  } catch (const std::invalid_argument&) {
    // Refused, as it should be: every message names the file.
  }
  return 0;
}
