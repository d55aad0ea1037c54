// skystop: the command line. main() parses and dispatches; every runner returns the exit
// code of interfaces.md (0 done, 1 internal error, 2 bad input).
#include "app/commands.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  CLI::App root{
      "skystop: quadrotor teleoperation simulator with an imminent-collision monitor and safe "
      "stopping interventions"};
  root.require_subcommand(1);
  std::vector<skystop::app::Command> commands;
  skystop::app::RegisterRun(root, &commands);
  skystop::app::RegisterExperiment(root, &commands);
#ifdef SKYSTOP_HAVE_RENDER
  skystop::app::RegisterShot(root, &commands);
#endif
  skystop::app::RegisterBench(root, &commands);
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "skystop: %s\n", e.what());
    if (root.get_subcommands().empty()) std::fprintf(stderr, "Run 'skystop --help' for the subcommands.\n");
    return 2;
  }
  try {
    for (const auto& c : commands)
      if (c.sub->parsed()) return c.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skystop: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
