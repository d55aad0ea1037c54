#pragma once
// Helpers shared by the commands that fly many trials (`experiment`, `falsify`): list and
// shard flags, number formatting for CSV, a pool of worker threads with a progress bar on
// stderr, and the command line as the user typed it.

#include "engine/override.h"
#include "safety/supervisor.h"

#include <CLI/CLI.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace skystop::app {

/// CLI11 checks shared by every command: a seed is a non-negative integer below 2^63 (a
/// negative one used to wrap to 18446744073709551615 or end in an internal error); a time
/// or count is a finite number >= 0 (NaN passed CLI11's own NonNegativeNumber).
const CLI::Validator& SeedCheck();
/// --max-time: seconds in [0, kMaxFlightTime].
const CLI::Validator& MaxTimeCheck();
/// A finite decimal number in the one grammar of engine/number.h (no hex, spaces, inf, nan).
const CLI::Validator& DecimalCheck();
/// An integer in [lo, hi] (counts and sizes: `--trials` has a cap, stated in the message).
CLI::Validator IntRangeCheck(long long lo, long long hi);

/// Splits "a,b,,c" into {"a", "b", "c"} (empty items dropped).
std::vector<std::string> SplitList(const std::string& s);

/// Fixed-point text of x with `prec` decimals; "nan" when not finite.
std::string Fixed(double x, int prec = 4);

/// `--shard I/N`: 0 <= index < count.
struct Shard {
  int index = 0, count = 1;
  std::string Text() const { return std::to_string(index) + "/" + std::to_string(count); }
};
/// Parses "I/N" (empty: 0/1); throws InputError naming `flag`.
Shard ParseShard(const std::string& s, const std::string& flag);

/// Parses a comma-separated list of safety modes (off, on, brake, limiter) or "all"; throws
/// InputError naming `flag` for an empty list or an unknown mode.
std::vector<std::string> ParseModes(const std::string& s, const std::string& flag);
/// One safety mode given to `flag`; throws InputError naming the flag and the modes.
safety::Method ParseMode(const std::string& s, const std::string& flag);

/// Runs work(0) .. work(n - 1) on `jobs` threads. Unless `quiet`, draws a progress bar on
/// stderr ("[###---] d/n trials, <status()>, X s elapsed, ~Y s left"), redrawn in place on a
/// terminal and every 10 % otherwise. `done_before` and `total` place this batch inside a
/// longer campaign (the bar counts from done_before to total). Throws std::runtime_error
/// with the first failure's message after all threads have stopped.
void RunParallel(size_t n, int jobs, const std::function<void(size_t)>& work, bool quiet,
                 const std::function<std::string()>& status, long t0_us, size_t done_before = 0,
                 size_t total = 0);

/// Ends a progress bar drawn by RunParallel (prints the final state and a newline).
void FinishProgress(size_t done, size_t total, const std::string& status, long t0_us);

/// Adds `--set SECTION.KEY=VALUE` and `--fault NAME=VALUE` (repeatable; interfaces.md
/// section 6) to `sub`.
void AddSetOption(CLI::App* sub, std::vector<std::string>* sets, std::vector<std::string>* faults);
/// Parses both (faults become section "fault"); throws InputError naming the argument.
Overrides ParseSetsAndFaults(const std::vector<std::string>& sets, const std::vector<std::string>& faults);
/// " --set 'a.b=1' --set ..." for a command line that replays the overrides.
std::string SetArgs(const std::vector<std::string>& texts);

/// "skystop <name> --flag value ...": the options the user gave to `sub`, for reports.
/// Options named in `skip` are left out (a resume's key). An option given several times
/// (--set) is written once per value.
std::string CommandLine(const CLI::App* sub, const std::vector<std::string>& skip = {});

}  // namespace skystop::app
