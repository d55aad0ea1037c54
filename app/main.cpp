// skystop: the command line. main() parses and dispatches; every runner returns the exit
// code of interfaces.md (0 done, 1 internal error, 2 bad input).
#include "app/commands.h"
#include "app/io.h"

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  CLI::App root{
      "skystop: quadrotor teleoperation simulator with an imminent-collision monitor and safe "
      "stopping interventions"};
  root.require_subcommand(1);
  std::vector<skystop::app::Command> commands;
  skystop::app::RegisterRun(root, &commands);
  skystop::app::RegisterExperiment(root, &commands);
  skystop::app::RegisterFalsify(root, &commands);
  skystop::app::RegisterShot(root, &commands);
  skystop::app::RegisterBench(root, &commands);
  skystop::app::RegisterPlay(root, &commands);
  skystop::app::RegisterReplay(root, &commands);
  skystop::app::RegisterSessions(root, &commands);
  skystop::app::RegisterParams(root, &commands);
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    if (root.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      std::string names;
      for (const auto& c : commands) names += (names.empty() ? "" : ", ") + c.sub->get_name();
      std::fprintf(stderr, "skystop: unknown subcommand '%s' (expected one of: %s)\n", argv[1],
                   names.c_str());
    } else {
      std::fprintf(stderr, "skystop: %s (see --help)\n", e.what());
    }
    return 2;
  }
  // The game's window loop takes SIGINT from SDL as a quit event; play and replay keep that
  // (and the default action). Every other command stops cleanly on SIGINT / SIGTERM.
  bool interactive = false;
  for (const auto& c : commands)
    interactive = interactive || (c.sub->parsed() && (c.sub->get_name() == "play" || c.sub->get_name() == "replay"));
  if (!interactive) skystop::app::InstallInterruptHandlers();
  try {
    for (const auto& c : commands)
      if (c.sub->parsed()) return c.run();
  } catch (const skystop::app::Interruption& e) {
    std::fprintf(stderr, "skystop: interrupted; %s\n", e.what());
    return 130;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skystop: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
