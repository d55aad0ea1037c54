#include "app/commands.h"
namespace skystop::app {
void RegisterExperiment(CLI::App&, std::vector<Command>*) {}
}  // namespace skystop::app
