// Writes a small results directory with the real CLI and the fake trial
// (2 scenarios x 2 trials, one failed), for the notebook exporter's test.
// Usage: make_fake_results OUT_DIR
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "experiments/cli.h"
#include "tests/experiments/fake_trial.h"
#include "tests/experiments/test_support.h"

int main(int argc, char** argv) {
  using namespace ctcr::experiments;
  if (argc != 2) {
    std::cerr << "usage: make_fake_results OUT_DIR\n";
    return 2;
  }
  std::filesystem::remove_all(argv[1]);
  CliHooks hooks;
  hooks.trial = [](const TrialConfig& c, const TrialSpec& s, const ProgressFn& p) {
    if (s.trial_id == "two_spheres-p1-s1") throw std::runtime_error("fake failure");
    return testing::FakeTrial(c, s, p);
  };
  std::string plan = testing::SourceDir() + "/experiments/table2.yaml";
  std::vector<std::string> args = {"ctcr-suction", "run", plan, "--out", argv[1], "--trials",
                                   "bowl-p0-*,two_spheres-p1-*", "--progress", "lines"};
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  // One trial fails on purpose, and `run` says so with exit status 1 (issue 39); any
  // other status is a real failure.
  const int status =
      RunCli(static_cast<int>(cargs.size()), cargs.data(), hooks, std::cout, std::cerr);
  if (status != 1) {
    std::cerr << "make_fake_results: run exited " << status << ", expected 1 (one failed trial)\n";
    return status == 0 ? 1 : status;
  }
  return 0;
}
