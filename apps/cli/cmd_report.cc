// spatialchain report: a self-contained HTML page for an episode, experiment or ablation folder.
#include <iostream>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "command.h"
#include "spatialchain/report/report.h"

namespace spatialchain::cli {
namespace {

struct ReportArgs {
  std::string path;
  std::string out;
  report::ReportOptions options;
  bool no_episode_pages = false;
};

void Run(const ReportArgs& a) {
  report::ReportOptions options = a.options;
  options.write_episode_reports = !a.no_episode_pages;
  std::string written;
  try {
    written = report::WriteReport(a.path, a.out, options);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::cout << "wrote " << written << " (self-contained; open it in a browser)\n";
}

void Setup(CLI::App& top) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = top.add_subcommand(
      "report",
      "Write an offline HTML page for an episode folder (simulate --out), an "
      "experiment folder (experiment --out) or an ablation folder (merge --out)");
  cmd->add_option("PATH", args->path, "episode, experiment or ablation folder")->required();
  cmd->add_option("--out", args->out, "HTML file to write (default PATH/report.html)");
  cmd->add_option("--js-dir", args->options.javascript_dir,
                  "where libjs-three and libjs-chart.js are installed")
      ->capture_default_str();
  cmd->add_flag("--no-episode-pages", args->no_episode_pages,
                "experiment: do not write report.html into episode folders that lack one");
  cmd->callback([args] { Run(*args); });
}

}  // namespace

SC_REGISTER_COMMAND(report, "report", Setup);

}  // namespace spatialchain::cli
