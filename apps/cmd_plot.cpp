// keepout plot RUN_DIR [RUN_DIR ...] -o FIGURE | keepout plot --animate RUN_DIR -o FILE.gif
// Runs the figures tool, `python3 -m keepout.plot` (python/keepout/plot.py),
// found by locateFiguresTool(); its exit code is passed through.
#include <unistd.h>

#include <fmt/format.h>
#include <memory>

#include "commands.hpp"
#include "figures_tool.hpp"

namespace keepout::cli {

namespace {

int runPlot(const std::vector<std::string>& args) {
  const FiguresTool tool = locateFiguresTool();
  std::vector<std::string> argv = {tool.python, "-m", "keepout.plot"};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  cargv.reserve(argv.size() + 1);
  for (std::string& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  setenv("KEEPOUT_PLOT_PROG", "keepout plot", 1);  // the tool's --help and usage name this command
  execv(cargv[0], cargv.data());
  throw std::runtime_error(fmt::format("cannot run {}: set KEEPOUT_PYTHON to a Python 3 with numpy and matplotlib "
                                      "(make deps installs Debian's)",
                                      tool.python));
}

}  // namespace

void addPlotCommand(CLI::App& app, Command& run) {
  auto args = std::make_shared<std::vector<std::string>>();
  auto* sub = app.add_subcommand("plot", "Draw the paper's figure panels from run directories (PNG/SVG/PDF), or "
                                         "--animate one run to a GIF; `keepout plot --help` lists its options");
  sub->set_help_flag();  // --help goes to the figures tool, which documents its own options
  sub->allow_extras();
  sub->prefix_command();
  sub->callback([&run, args, sub] {
    *args = sub->remaining();
    run = [args] { return runPlot(*args); };
  });
}

}  // namespace keepout::cli
