// report_fixture episode DIR [TICKS] | experiment DIR | ablation DIR [--report]: writes the
// synthetic folders of report_fixture.h (and, with --report, their pages) for the browser test
// and the first-frame benchmark.
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <string>

#include "report_fixture.h"
#include "spatialchain/report/report.h"

int main(int argc, char** argv) {
  using namespace spatialchain::report;
  if (argc < 3) {
    std::cerr << "usage: report_fixture episode|experiment|ablation DIR [TICKS] [--report]\n";
    return 2;
  }
  const std::string kind = argv[1], dir = argv[2];
  bool report = false;
  testing::FixtureOptions options;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--report") {
      report = true;
    } else {
      options.ticks = std::atoi(argv[i]);
    }
  }
  try {
    if (kind == "episode") {
      testing::WriteEpisodeFolder(dir, options);
    } else if (kind == "experiment") {
      testing::WriteExperimentFolder(dir);
    } else if (kind == "ablation") {
      testing::WriteAblationFolder(dir);
    } else {
      std::cerr << "report_fixture: unknown kind '" << kind << "'\n";
      return 2;
    }
    if (report) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::string page = WriteReport(dir);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cout << "wrote " << page << " in " << s << " s\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "report_fixture: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
