// ctcr_ik: joints for target tip positions (hybrid IK, WDLS from home).
//   in : x y z [mm] per row
//   out: alpha_inner alpha_middle alpha_outer [rad] beta_inner beta_middle beta_outer [mm]
//        residual [mm] converged(0/1)
// Each row starts from the previous row's answer (a path); --from-home resets.
// A malformed row is reported on stderr with its line number and answered by
// "nan nan nan nan nan nan nan 0", so output row k answers input row k.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "robot/hybrid_ik.h"
#include "robot/tools/fk_rows.h"
#include "tools/config/config.h"

int main(int argc, char** argv) {
  CLI::App app{"CTCR inverse kinematics: tip positions (mm) in, joints out"};
  std::string input = "-", tubes_path, cache_path;
  bool from_home = false;
  int table_samples = 0;
  app.add_option("input", input, "Target rows file ('-' or absent: standard input)");
  app.add_option("--tubes", tubes_path, "Tube-set YAML (default: Table I)");
  // 72 bytes a sample: 5 million is 360 MB, more than a 2-core machine's table needs.
  constexpr int kMaxTableSamples = 5'000'000;
  auto* samples = app.add_option("--table-samples", table_samples, "Lookup table size N (0: WDLS only)")
                      ->check(CLI::Range(0, kMaxTableSamples));
  app.add_option("--table-cache", cache_path, "Binary cache file for the lookup table")->needs(samples);
  app.add_flag("--from-home", from_home, "Start every row from the home pose");
  CLI11_PARSE(app, argc, argv);
  try {
    using namespace ctcr::robot;
    TubeSet tubes;
    if (!tubes_path.empty()) tubes = ctcr::config::LoadYamlFile<TubeSet>(tubes_path);
    const CtcrModel model(tubes);
    std::shared_ptr<const LookupTable> table;
    if (table_samples > 0) {
      LookupTableConfig cfg;
      cfg.num_samples = table_samples;
      table = std::make_shared<const LookupTable>(cache_path.empty() ? LookupTable::Build(model, cfg)
                                                  : LookupTable::LoadOrBuild(model, cfg, cache_path));
    }
    const HybridIk ik(model, IkConfig{}, table);
    std::ifstream file;
    std::istream* in = &std::cin;
    if (input != "-") {
      file.open(input);
      if (!file) {
        std::cerr << "ctcr_ik: cannot open " << input << "\n";
        return 2;
      }
      in = &file;
    }
    FkState state;
    Joints q = model.Home();
    int failed = 0;
    std::string line;
    for (int line_no = 1; std::getline(*in, line); ++line_no) {
      const auto row = tools::ParseTargetRow(line);
      if (!row) continue;
      if (!row->ok) {
        std::cerr << input << ":" << line_no << ": " << row->error << " (want: x y z [mm])\n";
        std::printf("nan nan nan nan nan nan nan 0\n");
        ++failed;
        continue;
      }
      IkRequest req;
      req.p_B_target = row->values * 1e-3;
      req.q_current = from_home ? model.Home() : q;
      const IkResult res = ik.Solve(req, &state);
      q = res.q;
      const auto q_mm = JointsToRadMm(res.q);
      std::printf("%.9f %.9f %.9f %.6f %.6f %.6f %.6f %d\n", q_mm[0], q_mm[1], q_mm[2], q_mm[3], q_mm[4],
                  q_mm[5], res.residual * 1e3, res.converged ? 1 : 0);
      if (!res.converged) ++failed;
    }
    return failed > 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "ctcr_ik: " << e.what() << "\n";
    return 2;
  }
}
