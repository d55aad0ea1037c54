// skystop: the command line. main() parses and dispatches; every runner returns the exit
// code of interfaces.md (0 done, 1 internal error, 2 bad input).
#include "app/commands.h"
#include "app/io.h"
#include "engine/errors.h"
#include "engine/version.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <exception>
#include <string>

namespace {

/// The first flag among argv[first..] that `sub` does not know ("--saftey" of
/// "--saftey=off"), or "" when every flag is known.
std::string UnknownFlag(const CLI::App& sub, int first, int argc, char** argv) {
  std::vector<std::string> known;
  for (const CLI::Option* opt : sub.get_options()) {
    for (const std::string& l : opt->get_lnames()) known.push_back("--" + l);
    for (const std::string& s : opt->get_snames()) known.push_back("-" + s);
  }
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;  // the rest are values
    const bool flag = a.size() > 2 && a.rfind("--", 0) == 0;
    const bool short_flag = a.size() == 2 && a[0] == '-' && std::isalpha(static_cast<unsigned char>(a[1]));
    if (!flag && !short_flag) continue;
    a = a.substr(0, a.find('='));
    if (std::find(known.begin(), known.end(), a) == known.end()) return a;
  }
  return "";
}

/// Reports a command line CLI11 refused, once, for every subcommand alike (exit 2): an
/// unknown subcommand with the closest one, an unknown flag by name with the closest flag
/// of its subcommand, anything else in CLI11's words.
int ParseFailure(const CLI::App& root, const CLI::ParseError& e, const std::vector<skystop::app::Command>& commands,
                 int argc, char** argv) {
  std::vector<std::string> names;
  for (const auto& c : commands) names.push_back(c.sub->get_name());
  const std::string given = argc > 1 ? argv[1] : "";
  const auto sub = std::find_if(commands.begin(), commands.end(),
                                [&](const skystop::app::Command& c) { return c.sub->get_name() == given; });
  if (sub == commands.end() && !given.empty() && given[0] != '-') {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    std::fprintf(stderr, "skystop: unknown subcommand '%s'%s (expected one of: %s)\n", given.c_str(),
                 skystop::DidYouMean(given, names).c_str(), list.c_str());
    return 2;
  }
  if (sub == commands.end()) {
    const std::string flag = UnknownFlag(root, 1, argc, argv);
    std::fprintf(stderr, "skystop: %s (see skystop --help)\n",
                 flag.empty() ? e.what() : ("unknown flag " + flag + " (expected a subcommand first)").c_str());
    return 2;
  }
  const std::string flag = UnknownFlag(*sub->sub, 2, argc, argv);
  if (!flag.empty()) {
    std::vector<std::string> flags;
    for (const CLI::Option* opt : sub->sub->get_options())
      for (const std::string& l : opt->get_lnames()) flags.push_back("--" + l);
    const std::string close = skystop::ClosestName(flag, flags);
    std::fprintf(stderr, "skystop %s: unknown flag %s%s (see skystop %s --help)\n", given.c_str(), flag.c_str(),
                 close.empty() ? "" : ("; did you mean " + close + "?").c_str(), given.c_str());
    return 2;
  }
  std::fprintf(stderr, "skystop %s: %s (see skystop %s --help)\n", given.c_str(), e.what(), given.c_str());
  return 2;
}

}  // namespace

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
    return ParseFailure(root, e, commands, argc, argv);
  }
  // Every command stops cleanly on SIGINT / SIGTERM: a flag its loops poll (play's frame
  // loop too: SDL is told to leave the signals alone), then exit 130 with what was kept.
  skystop::app::InstallInterruptHandlers();
  try {
    for (const auto& c : commands)
      if (c.sub->parsed()) return c.run();
  } catch (const skystop::app::Interruption& e) {
    std::fprintf(stderr, "skystop: interrupted; %s\n", e.what());
    return 130;
  } catch (const skystop::InputError& e) {  // bad input a command did not catch (a shader, say)
    std::fprintf(stderr, "skystop: %s\n", e.what());
    return 2;
  } catch (const skystop::WriteError& e) {  // a full disk, an I/O error: the environment, not a bug
    std::fprintf(stderr, "skystop: %s; the earlier content of that file, if any, is kept\n", e.what());
    return skystop::kExitWriteFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skystop: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
