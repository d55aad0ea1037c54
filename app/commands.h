#pragma once
// Each subcommand registers itself on the root CLI11 app and leaves a runner that main()
// calls after parsing. Runners return the process exit code (0, 1 or 2: interfaces.md).

#include <CLI/CLI.hpp>

#include <functional>
#include <vector>

namespace skystop::app {

/// A registered subcommand and what to run when it was chosen.
struct Command {
  CLI::App* sub = nullptr;
  std::function<int()> run;
};

struct VideoOptions;
/// The video flags run and replay share (--size, --fps, --camera, --top-window, --legend,
/// --from, --to, --around-stops), into *vo.
void AddVideoFlags(CLI::App* sub, VideoOptions* vo);

void RegisterRun(CLI::App& root, std::vector<Command>* commands);
void RegisterShot(CLI::App& root, std::vector<Command>* commands);
void RegisterBench(CLI::App& root, std::vector<Command>* commands);
void RegisterExperiment(CLI::App& root, std::vector<Command>* commands);
void RegisterPlay(CLI::App& root, std::vector<Command>* commands);
void RegisterReplay(CLI::App& root, std::vector<Command>* commands);
void RegisterSessions(CLI::App& root, std::vector<Command>* commands);
void RegisterFalsify(CLI::App& root, std::vector<Command>* commands);
void RegisterParams(CLI::App& root, std::vector<Command>* commands);
void RegisterGamepad(CLI::App& root, std::vector<Command>* commands);

}  // namespace skystop::app
