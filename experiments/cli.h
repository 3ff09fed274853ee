#pragma once
// The `ctcr-suction` command line, as a function of its hooks, so tests drive
// the real CLI with a fake trial. main.cpp passes RunTrial and WriteDataset.

#include <functional>
#include <ostream>
#include <string>

#include "experiments/run_trial.h"
#include "experiments/runner.h"

namespace ctcr::experiments {

using DatasetFn = std::function<DatasetResult(const TrialConfig&, const TrialSpec&,
                                              const DatasetRequest&, const ProgressFn&)>;

struct CliHooks {
  TrialFn trial;
  bool process_per_trial = false;  ///< `run`: each trial in a child process (RunRequest)
  DatasetFn dataset;
  std::string python = "/usr/bin/python3";  ///< Debian's, never a pyenv one
  std::string notebook_script;              ///< notebooks_export/export_notebook.py
};

/// Parses and runs one command; returns the process exit status
/// (0 ok, 2 bad usage or input, 1 other error).
int RunCli(int argc, char** argv, const CliHooks& hooks, std::ostream& out, std::ostream& err);

}  // namespace ctcr::experiments
