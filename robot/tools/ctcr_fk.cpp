// ctcr_fk: tip pose for rows of joints.
//   in : alpha_inner alpha_middle alpha_outer [rad] beta_inner beta_middle beta_outer [mm]
//   out: x y z [mm] qw qx qy qz (base frame B; rotation = inner tube material frame)
// A row that fails is reported on stderr with its line number and answered by
// "nan nan nan nan nan nan nan", so output row k answers input row k; the run goes
// on and the exit code is 1 if any row failed.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>

#include "robot/tools/fk_rows.h"
#include "tools/config/config.h"

int main(int argc, char** argv) {
  CLI::App app{"CTCR forward kinematics: joint rows in, tip pose rows out"};
  std::string input = "-";
  std::string tubes_path;
  app.add_option("input", input, "Joint rows file ('-' or absent: standard input)");
  app.add_option("--tubes", tubes_path, "Tube-set YAML (default: Table I, see robot/data/table1.yaml)");
  CLI11_PARSE(app, argc, argv);
  try {
    ctcr::robot::TubeSet tubes;
    if (!tubes_path.empty()) tubes = ctcr::config::LoadYamlFile<ctcr::robot::TubeSet>(tubes_path);
    const ctcr::robot::CtcrModel model(tubes);
    int failed = 0;
    if (input == "-") {
      failed = ctcr::robot::tools::RunFk(model, std::cin, "<stdin>", std::cout, std::cerr);
    } else {
      std::ifstream f(input);
      if (!f) {
        std::cerr << "ctcr_fk: cannot open " << input << "\n";
        return 2;
      }
      failed = ctcr::robot::tools::RunFk(model, f, input, std::cout, std::cerr);
    }
    if (failed > 0) std::cerr << "ctcr_fk: " << failed << " row(s) failed\n";
    return failed > 0 ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "ctcr_fk: " << e.what() << "\n";
    return 2;
  }
}
