// skystop: the command line. main() parses and dispatches; every runner returns the exit
// code of interfaces.md (0 done, 1 internal error, 2 bad input).
#include "app/commands.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/version.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
  CLI::App root{
      "skystop: quadrotor teleoperation simulator with an imminent-collision monitor and safe "
      "stopping interventions"};
  root.require_subcommand(1);
  root.set_version_flag("--version", std::string("skystop ") + skystop::Version());
  root.footer("Every command has --help with an example. Start with:\n"
              "  skystop run --world forest --pilot operator --safety on\n"
              "  skystop experiment --out runs/paper        (the paper's tables)\n"
              "  skystop play                               (fly it yourself)\n"
              "  skystop params                             (every parameter)");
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
  skystop::app::RegisterGamepad(root, &commands);
  try {
    root.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return root.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return root.exit(e);
  } catch (const CLI::ParseError& e) {
    std::vector<std::string> names;
    for (const auto& c : commands) names.push_back(c.sub->get_name());
    if (root.get_subcommands().empty() && argc > 1 && argv[1][0] != '-') {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      std::fprintf(stderr, "skystop: unknown subcommand '%s'%s (expected one of: %s)\n", argv[1],
                   skystop::DidYouMean(argv[1], names).c_str(), list.c_str());
      return 2;
    }
    // A mistyped flag: name the closest flag of the subcommand.
    std::string hint;
    for (const auto& c : commands) {
      if (argc < 2 || c.sub->get_name() != argv[1]) continue;
      std::vector<std::string> flags;
      for (const CLI::Option* opt : c.sub->get_options())
        for (const std::string& l : opt->get_lnames()) flags.push_back("--" + l);
      for (int i = 2; i < argc && hint.empty(); ++i) {
        std::string a = argv[i];
        if (a.rfind("--", 0) != 0) continue;
        a = a.substr(0, a.find('='));
        if (std::find(flags.begin(), flags.end(), a) == flags.end()) {
          const std::string close = skystop::ClosestName(a, flags);
          if (!close.empty()) hint = "; did you mean " + close + "?";
        }
      }
    }
    std::fprintf(stderr, "skystop: %s%s (see --help)\n", e.what(), hint.c_str());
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
