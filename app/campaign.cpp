#include "app/campaign.h"

#include "app/io.h"
#include "engine/errors.h"
#include "engine/number.h"
#include "engine/trial.h"
#include "engine/param_table.h"
#include "engine/trial.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace skystop::app {

std::vector<std::string> SplitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string Fixed(double x, int prec) {
  if (!std::isfinite(x)) return "nan";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", prec, x);
  return b;
}

namespace {
// Digits only, at most `max_digits` of them: no sign, no overflow.
bool Digits(const std::string& s, size_t max_digits) {
  return !s.empty() && s.size() <= max_digits &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}
}  // namespace

const CLI::Validator& SeedCheck() {
  static const CLI::Validator v(
      [](std::string& s) -> std::string {
        if (!Digits(s, 19) || (s.size() == 19 && s > "9223372036854775807"))
          return "expected a non-negative integer seed below 2^63, got '" + s + "'";
        return "";
      },
      "SEED");
  return v;
}

const CLI::Validator& MaxTimeCheck() {
  static const CLI::Validator v(
      [](std::string& s) -> std::string {
        double d = 0;
        if (!ParseDecimal(s, &d) || d < 0 || d > kMaxFlightTime)
          return "expected seconds in [0, " + std::to_string(static_cast<int>(kMaxFlightTime)) + "], got '" + s + "'";
        return "";
      },
      "SECONDS");
  return v;
}

const CLI::Validator& DecimalCheck() {
  static const CLI::Validator v(
      [](std::string& s) -> std::string {
        double d = 0;
        if (!ParseDecimal(s, &d)) return "expected a finite decimal number, got '" + s + "'";
        return "";
      },
      "NUMBER");
  return v;
}

void AddSetOption(CLI::App* sub, std::vector<std::string>* sets, std::vector<std::string>* faults) {
  sub->add_option("--set", *sets,
                  "SECTION.KEY=VALUE: override a parameter for this command (repeatable; "
                  "`skystop params` lists them), e.g. --set safety.beta=0.25")
      ->take_all()
      ->allow_extra_args(false);
  sub->add_option("--fault", *faults,
                  "NAME=VALUE: inject a fault (repeatable; `skystop params --section fault` lists "
                  "them), e.g. --fault sensor.dropout=0.5 --fault wind.speed=3")
      ->take_all()
      ->allow_extra_args(false);
}

Overrides ParseSetsAndFaults(const std::vector<std::string>& sets, const std::vector<std::string>& faults) {
  Overrides all = ParseOverrides(sets);
  const Overrides f = ParseOverrides(faults, "--fault");
  all.insert(all.end(), f.begin(), f.end());
  return all;
}

std::string SetArgs(const std::vector<std::string>& texts) {
  std::string out;
  for (const std::string& t : texts)
    out += t.rfind("fault.", 0) == 0 ? " --fault " + ShellQuote(t.substr(6)) : " --set " + ShellQuote(t);
  return out;
}

CLI::Validator IntRangeCheck(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        const bool neg = !s.empty() && s[0] == '-';
        const std::string digits = neg ? s.substr(1) : s;
        if (!Digits(digits, 18)) return "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + s + "'";
        const long long v = (neg ? -1 : 1) * std::stoll(digits);
        if (v < lo || v > hi)
          return "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + s + "'";
        return "";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

Shard ParseShard(const std::string& s, const std::string& flag) {
  Shard sh;
  if (s.empty()) return sh;
  const size_t slash = s.find('/');
  const std::string i = slash == std::string::npos ? "" : s.substr(0, slash);
  const std::string n = slash == std::string::npos ? "" : s.substr(slash + 1);
  // At most 6 digits each: --shard 0/99999999999 used to wrap to 0/1215752191.
  if (!Digits(i, 6) || !Digits(n, 6))
    throw InputError(flag + ": expected I/N with 0 <= I < N <= 100000, got '" + s + "'");
  sh.index = std::stoi(i);
  sh.count = std::stoi(n);
  if (sh.count < 1 || sh.count > 100000 || sh.index >= sh.count)
    throw InputError(flag + ": expected I/N with 0 <= I < N <= 100000, got '" + s + "'");
  return sh;
}

safety::Method ParseMode(const std::string& s, const std::string& flag) {
  safety::Method m;
  if (!ParseMethod(s, &m)) throw InputError(flag + ": expected off, on, brake or limiter, got '" + s + "'");
  return m;
}

std::vector<std::string> ParseModes(const std::string& s, const std::string& flag) {
  std::vector<std::string> modes =
      s == "all" ? [] {
        std::vector<std::string> all;
        for (safety::Method m : AllMethods()) all.push_back(MethodName(m));
        return all;
      }()
                 : SplitList(s);
  if (modes.empty()) throw InputError(flag + ": expected a list of off, on, brake, limiter, or all");
  for (const std::string& m : modes) {
    safety::Method tmp;
    if (!ParseMethod(m, &tmp))
      throw InputError(flag + ": unknown safety mode '" + m + "' (expected off, on, brake, limiter or all)");
    if (std::count(modes.begin(), modes.end(), m) > 1)
      throw InputError(flag + ": safety mode '" + m + "' is listed twice");
  }
  return modes;
}

namespace {

void Progress(size_t done, size_t total, const std::string& status, double elapsed, bool final) {
  const int width = 30;
  const int fill = total ? static_cast<int>(width * done / total) : width;
  const double eta = done ? elapsed / done * (total - done) : 0;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu trials, %s, %.0f s elapsed, ~%.0f s left ",
               std::string(fill, '#').c_str(), std::string(width - fill, '-').c_str(), done, total,
               status.c_str(), elapsed, eta);
  if (final) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

}  // namespace

void RunParallel(size_t n, int jobs, const std::function<void(size_t)>& work, bool quiet,
                 const std::function<std::string()>& status, long t0_us, size_t done_before,
                 size_t total) {
  if (total == 0) total = done_before + n;
  std::atomic<size_t> next{0}, done{0};
  std::mutex error_mu;
  std::string error;
  std::exception_ptr write_error;  // a full disk is said as such, not as a failed trial
  std::atomic<bool> stop{false};    // no more work after a write failed
  auto worker = [&] {
    for (size_t k; (k = next.fetch_add(1)) < n;) {
      if (Interrupted() || stop) {
        next = n;  // hand out no more work
        break;
      }
      try {
        work(k);
      } catch (const WriteError&) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (!write_error) write_error = std::current_exception();
        stop = true;
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (error.empty()) error = e.what();
      }
      ++done;
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(n)));
  for (int j = 0; j < threads; ++j) pool.emplace_back(worker);
  const bool tty = isatty(2);
  size_t last_shown = done_before;
  while (done < n && !Interrupted() && !stop) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const size_t d = done_before + done;
    if (!quiet && (tty || d * 10 / std::max<size_t>(1, total) != last_shown * 10 / std::max<size_t>(1, total))) {
      Progress(d, total, status(), (WallMicros() - t0_us) * 1e-6, !tty);
      last_shown = d;
    }
  }
  for (auto& t : pool) t.join();
  if (!quiet && Interrupted()) std::fputc('\n', stderr);
  ThrowIfInterrupted("the trials in flight were finished, none was written");
  if (write_error) std::rethrow_exception(write_error);
  if (!error.empty()) throw std::runtime_error("a trial failed: " + error);
}

void FinishProgress(size_t done, size_t total, const std::string& status, long t0_us) {
  Progress(done, total, status, (WallMicros() - t0_us) * 1e-6, true);
}

std::string CommandLine(const CLI::App* sub, const std::vector<std::string>& skip) {
  std::string c = "skystop " + sub->get_name();
  auto quote = [](const std::string& v) {
    return v.find_first_of(" '\"\\$`;&|<>()*?[]{}!#~") == std::string::npos && !v.empty() ? v : ShellQuote(v);
  };
  for (const auto* opt : sub->get_options()) {
    if (!opt->count() || opt->get_name() == "--help") continue;
    if (std::find(skip.begin(), skip.end(), opt->get_name()) != skip.end()) continue;
    if (opt->get_expected_min() <= 0) {
      c += " " + opt->get_name();
      continue;
    }
    const std::vector<std::string> values = opt->as<std::vector<std::string>>();
    if (opt->get_expected_max() == 1) {  // one value per occurrence: --set a=1 --set b=2
      for (const std::string& v : values) c += " " + opt->get_name() + " " + quote(v);
    } else {
      c += " " + opt->get_name();
      for (const std::string& v : values) c += " " + quote(v);
    }
  }
  return c;
}

}  // namespace skystop::app
