// topex: the command-line front end: simulated missions, the exploration benchmark, the worlds.

#include "bench_command.hpp"
#include "ctl_command.hpp"
#include "sim_command.hpp"

#include <CLI/CLI.hpp>
#include <fmt/core.h>

int main(int argc, char** argv) {
  CLI::App app{"topex: graph-based topological exploration planning for aerial robots"};
  app.require_subcommand(1);
  topex::SimOptions sim;
  topex::addSimCommand(app, sim);
  topex::BenchOptions bench;
  topex::addBenchCommand(app, bench);
  topex::addWorldsCommand(app);
  topex::CtlOptions ctl;
  topex::addCtlCommand(app, ctl);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "topex: {}\n", e.what());
    return 2;
  }
  if (app.got_subcommand("sim")) return topex::runSim(sim);
  if (app.got_subcommand("bench")) return topex::runBench(bench);
  if (app.got_subcommand("worlds")) return topex::runWorlds();
  if (app.got_subcommand("ctl")) return topex::runCtl(ctl);
  return 2;
}
