// ctcr-suction: runs the paper's experiments (see experiments/README.md).
#include <iostream>

#include "experiments/cli.h"
#include "experiments/run_trial.h"

int main(int argc, char** argv) {
  using namespace ctcr::experiments;
  CliHooks hooks;
  hooks.trial = &RunTrial;
  hooks.process_per_trial = true;  // a crash in a trial (the GL driver) fails only that trial
  hooks.dataset = &WriteDataset;
  hooks.notebook_script = CTCR_NOTEBOOK_SCRIPT;
  return RunCli(argc, argv, hooks, std::cout, std::cerr);
}
