// skystop._skystop: the Python front end (interfaces.md section 8; docs/python.md). Like the
// CLI it converts and calls engine/ and safety/: a trial is engine::Trial, a summary is the
// JSON `skystop run --json` prints, bad input is the CLI's InputError message. The GIL is
// released while C++ flies; a Python pilot takes it back for its one call per control step.
#include "app/campaign.h"
#include "engine/errors.h"
#include "engine/param_table.h"
#include "engine/trial.h"
#include "engine/version.h"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace py = pybind11;

namespace skystop::python {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

long WallMicros() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

py::array_t<double> Vec(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  auto m = a.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) m(i) = v[i];
  return a;
}

py::array_t<double> Points(const std::vector<Eigen::Vector3d>& pts) {
  py::array_t<double> a({static_cast<py::ssize_t>(pts.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<py::ssize_t>(i), k) = pts[i][k];
  return a;
}

// ---------------------------------------------------------------- arguments

/// A Python value as the text `--set KEY=VALUE` takes (bool true/false, numbers as repr,
/// sequences as [a, b, c]); InputError for anything else.
std::string ValueText(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v) || py::isinstance<py::float_>(v)) return py::repr(v).cast<std::string>();
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::sequence>(v)) {
    std::string s = "[";
    for (const py::handle& x : v.cast<py::sequence>()) s += (s.size() > 1 ? ", " : "") + ValueText(key, x);
    return s + "]";
  }
  throw InputError(key + ": expected a number, a bool, a string or a list, got a " +
                   std::string(py::str(v.get_type().attr("__name__"))));
}

/// {"safety.beta": 0.25} -> ["safety.beta=0.25"]; None -> [].
std::vector<std::string> Assignments(const py::object& mapping, const char* what) {
  std::vector<std::string> out;
  if (mapping.is_none()) return out;
  if (!py::isinstance<py::dict>(mapping))
    throw InputError(std::string(what) + ": expected a dict of \"NAME\": value, got a " +
                     std::string(py::str(mapping.get_type().attr("__name__"))));
  for (const auto& [k, v] : mapping.cast<py::dict>()) {
    if (!py::isinstance<py::str>(k)) throw InputError(std::string(what) + ": expected string keys");
    const std::string key = k.cast<std::string>();
    out.push_back(key + "=" + ValueText(key, v));
  }
  return out;
}

/// The seed as --seed takes it: a non-negative integer below 2^63.
uint64_t SeedOf(const py::object& seed) {
  if (!py::isinstance<py::int_>(seed) || py::isinstance<py::bool_>(seed))
    throw InputError("seed: expected a non-negative integer seed below 2^63, got " + std::string(py::repr(seed)));
  const py::int_ limit(9223372036854775807LL);
  if (seed.attr("__lt__")(0).cast<bool>() || seed.attr("__gt__")(limit).cast<bool>())
    throw InputError("seed: expected a non-negative integer seed below 2^63, got " + std::string(py::repr(seed)));
  return seed.cast<uint64_t>();
}

double MaxTimeOf(const py::object& max_time) {
  if (max_time.is_none()) return 0.0;
  if (py::isinstance<py::bool_>(max_time) || !(py::isinstance<py::int_>(max_time) || py::isinstance<py::float_>(max_time)))
    throw InputError("max_time: expected seconds in [0, 3600], got " + std::string(py::repr(max_time)));
  const double d = max_time.cast<double>();
  if (!std::isfinite(d) || d < 0 || d > kMaxFlightTime)
    throw InputError("max_time: expected seconds in [0, 3600], got " + std::string(py::repr(max_time)));
  return d;
}

std::string TextArg(const py::object& v, const char* what) {
  if (!py::isinstance<py::str>(v))
    throw InputError(std::string(what) + ": expected a string (a built-in name or a file path), got " +
                     std::string(py::repr(v)));
  return v.cast<std::string>();
}

// ---------------------------------------------------------------- observation

/// What a pilot (and the caller between steps) sees: a value copied from the trial.
struct Observation {
  double t = 0;
  BodyState body;
  double yaw = 0;
  safety::VehicleState estimate;   ///< what the safety module was given at the last step
  StickCommand stick;              ///< the pilot's last stick (heading frame)
  safety::SupervisorOutput output; ///< what the supervisor let through at the last step
  std::string safety_state, phase;
  double c_stop_min = safety::kNaN;
  Eigen::Vector3d c_stop_point = Eigen::Vector3d::Constant(safety::kNaN);
  std::vector<Eigen::Vector3d> stop_plan;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double goal_radius = 0;
  int stops_issued = 0;
  long step = 0;
};

// Sim time on the nanosecond grid: step * dt as the timeline pilot reads it (t_i <= t + 1e-9),
// so that `t >= 0.5` in Python switches on the same step as a timeline entry at 0.5.
double SnapTime(double t) { return std::round(t * 1e9) / 1e9; }

Observation Observe(const Trial& trial) {
  Observation o;
  o.t = SnapTime(trial.t());
  o.step = std::lround(trial.t() / trial.dt());
  o.body = trial.body();
  o.yaw = trial.vehicle_state().yaw;
  o.estimate = trial.seen_state();
  o.stick = trial.last_stick();
  o.output = trial.supervisor_output();
  o.safety_state = safety::ToString(trial.supervisor().state());
  o.phase = safety::ToString(trial.supervisor().phase());
  const safety::Diagnostics& d = trial.supervisor().diagnostics();
  o.c_stop_min = d.c_stop_min;
  o.c_stop_point = d.c_stop_point_W;
  if (trial.supervisor().state() == safety::SupervisorState::kStopping) o.stop_plan = d.stop_path_W;
  o.goal = trial.world().goal_W;
  o.goal_radius = trial.world().goal_radius;
  o.stops_issued = static_cast<int>(trial.Summary().stops.size());
  return o;
}

// ---------------------------------------------------------------- Python pilots

/// Shared by a Python pilot and its clones: the trial they fly (for the observation) and
/// the first error the callable raised.
struct PilotContext {
  const Trial* trial = nullptr;
  std::string error;
};

/// A pilot that calls a Python callable once per control step: pilot(obs) -> (forward,
/// left, up, yaw_rate_deg). A bad return or an exception is recorded in the context (the
/// caller ends the trial and raises) and the sticks go neutral; nothing is thrown through
/// the engine.
class PyPilot final : public Pilot {
 public:
  PyPilot(py::object fn, std::shared_ptr<PilotContext> ctx) : fn_(std::move(fn)), ctx_(std::move(ctx)) {
    name_ = py::hasattr(fn_, "__name__") ? py::str(fn_.attr("__name__")).cast<std::string>()
                                         : py::str(fn_.get_type().attr("__name__")).cast<std::string>();
  }
  ~PyPilot() override {
    py::gil_scoped_acquire gil;
    fn_ = py::object();
  }
  std::string Kind() const override { return name_; }
  std::unique_ptr<Pilot> Clone() const override {
    py::gil_scoped_acquire gil;
    // A saved trial must fly on exactly as it did: the pilot's own state is copied too.
    py::object copy = py::module_::import("copy").attr("deepcopy")(fn_);
    auto p = std::make_unique<PyPilot>(copy, ctx_);
    p->name_ = name_;
    return p;
  }
  StickCommand Command(const PilotView& view) override {
    py::gil_scoped_acquire gil;
    if (!ctx_->error.empty() || ctx_->trial == nullptr) return StickCommand{};
    try {
      Observation obs = Observe(*ctx_->trial);
      obs.t = SnapTime(view.t);
      const py::object r = fn_(obs);
      return Parse(r, obs);
    } catch (py::error_already_set& e) {
      ctx_->error = Where(view.t) + ": the pilot raised " + std::string(e.what());
    } catch (const std::exception& e) {
      ctx_->error = Where(view.t) + ": " + e.what();
    }
    return StickCommand{};
  }
  void set_context(std::shared_ptr<PilotContext> ctx) { ctx_ = std::move(ctx); }

 private:
  std::string Where(double t) const {
    std::ostringstream s;
    s << "pilot '" << name_ << "' at step " << std::lround(t / ctx_->trial->dt()) << " (t = " << SnapTime(t) << " s)";
    return s.str();
  }
  StickCommand Parse(const py::object& r, const Observation& obs) {
    double v[4];
    bool ok = py::isinstance<py::sequence>(r) && !py::isinstance<py::str>(r) && py::len(r) == 4;
    if (ok) {
      const py::sequence seq = r.cast<py::sequence>();
      for (int i = 0; i < 4 && ok; ++i) {
        const py::object x = seq[i];
        ok = !py::isinstance<py::bool_>(x) && PyNumber_Check(x.ptr());
        if (ok) {
          v[i] = py::float_(x).cast<double>();
          if (!std::isfinite(v[i])) {
            ctx_->error = Where(obs.t) + ": expected finite stick values, got " + std::string(py::repr(r));
            return StickCommand{};
          }
        }
      }
    }
    if (!ok) {
      ctx_->error = Where(obs.t) + ": expected (forward, left, up, yaw_rate_deg), four numbers, got " +
                    std::string(py::repr(r));
      return StickCommand{};
    }
    StickCommand c;
    c.forward = v[0];
    c.left = v[1];
    c.up = v[2];
    c.yaw_rate = v[3] / kDegPerRad;
    return c;
  }

  py::object fn_;
  std::shared_ptr<PilotContext> ctx_;
  std::string name_;
};

/// A pilot whose stick the caller sets before each step (the env's action).
class ActionPilot final : public Pilot {
 public:
  std::string Kind() const override { return "env"; }
  std::unique_ptr<Pilot> Clone() const override { return std::make_unique<ActionPilot>(*this); }
  StickCommand Command(const PilotView&) override { return stick; }
  StickCommand stick;
};

// ---------------------------------------------------------------- trials

/// Everything `skystop run` takes, checked as the CLI checks it.
TrialConfig ConfigOf(const py::object& world, const std::string& pilot_label, const std::string& safety,
                     const py::object& seed, const py::object& max_time, const py::object& overrides,
                     const py::object& faults) {
  const std::string w = TextArg(world, "world");
  const safety::Method method = app::ParseMode(safety, "safety");
  const uint64_t s = SeedOf(seed);
  const double mt = MaxTimeOf(max_time);
  const Overrides o = app::ParseSetsAndFaults(Assignments(overrides, "overrides"), Assignments(faults, "faults"));
  return MakeTrialConfig(w, pilot_label, method, s, mt, o);
}

py::object JsonLoads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

/// A saved trial (Trial.save()).
struct Snapshot {
  std::shared_ptr<TrialState> state;
  std::string config_key;  ///< the trial it came from must match the one it goes back into
};

/// skystop.Trial: a trial stepped from Python.
class PyTrial {
 public:
  PyTrial(const py::object& world, const py::object& pilot, const std::string& safety, const py::object& seed,
          const py::object& max_time, const py::object& overrides, const py::object& faults) {
    ctx_ = std::make_shared<PilotContext>();
    const bool callable = !py::isinstance<py::str>(pilot) && PyCallable_Check(pilot.ptr());
    if (!callable && !py::isinstance<py::str>(pilot))
      throw InputError("pilot: expected a built-in name, a pilot file or a callable pilot(obs), got " +
                       std::string(py::repr(pilot)));
    const std::string label = callable ? "timeline" : pilot.cast<std::string>();
    TrialConfig cfg = ConfigOf(world, label, safety, seed, max_time, overrides, faults);
    if (callable) {
      for (const Override& ov : cfg.overrides)
        if (ov.section == "operator")
          throw InputError("overrides: " + ov.Text() + ": operator.* overrides apply only to the operator model");
      auto p = std::make_unique<PyPilot>(pilot, ctx_);
      cfg.pilot = p->Kind();
      trial_ = std::make_unique<Trial>(cfg, std::move(p), WallMicros);
    } else {
      trial_ = std::make_unique<Trial>(cfg, WallMicros);
    }
    ctx_->trial = trial_.get();
    std::ostringstream key;
    key << cfg.world.name << "|" << cfg.pilot << "|" << MethodName(cfg.method) << "|" << cfg.seed;
    key_ = key.str();
  }

  /// Flies up to n control steps; returns how many were flown.
  long Step(long n) {
    if (n < 0) throw InputError("step: expected n >= 0, got " + std::to_string(n));
    long flown = 0;
    {
      py::gil_scoped_release nogil;
      while (flown < n && !trial_->Done() && ctx_->error.empty()) {
        trial_->Step();
        ++flown;
      }
    }
    RaiseIfPilotFailed();
    return flown;
  }
  void RaiseIfPilotFailed() {
    if (ctx_->error.empty()) return;
    trial_->Abort("timeout");
    if (!reported_) {
      reported_ = true;
      throw PilotFailure(ctx_->error);
    }
  }
  bool Done() const { return trial_->Done(); }
  py::object Summary() const {
    py::object d = JsonLoads(SummaryJson(trial_->SummarySoFar()));
    if (!ctx_->error.empty()) d["error"] = ctx_->error;
    return d;
  }
  Snapshot Save() const { return {std::make_shared<TrialState>(trial_->Save()), key_}; }
  void Restore(const Snapshot& s) {
    if (!s.state) throw InputError("restore: expected a state from Trial.save()");
    if (s.config_key != key_)
      throw InputError("restore: the state was saved from another trial (" + s.config_key + "), this one is " + key_);
    TrialState st = *s.state;
    if (auto* p = dynamic_cast<PyPilot*>(st.pilot.get())) p->set_context(ctx_);
    trial_->Restore(st);
    ctx_->error.clear();
    reported_ = false;
  }
  Observation Obs() const { return Observe(*trial_); }
  const Trial& trial() const { return *trial_; }

  struct PilotFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
  };

 private:
  std::unique_ptr<Trial> trial_;
  std::shared_ptr<PilotContext> ctx_;
  std::string key_;
  bool reported_ = false;
};

py::object Run(const py::object& world, const py::object& pilot, const std::string& safety, const py::object& seed,
               const py::object& max_time, const py::object& overrides, const py::object& faults) {
  PyTrial t(world, pilot, safety, seed, max_time, overrides, faults);
  while (!t.Done()) t.Step(1 << 20);
  return t.Summary();
}

// ---------------------------------------------------------------- the map

/// A point given as three numbers (a list, a tuple or an array); InputError otherwise.
Eigen::Vector3d PointOf(const py::object& p, const char* what) {
  Eigen::Vector3d v;
  bool ok = py::isinstance<py::sequence>(p) && !py::isinstance<py::str>(p) && py::len(p) == 3;
  if (!ok && py::isinstance<py::array>(p)) ok = py::len(p) == 3;
  for (int i = 0; ok && i < 3; ++i) {
    const py::object x = p[py::int_(i)];
    ok = !py::isinstance<py::bool_>(x) && PyNumber_Check(x.ptr());
    if (ok) v[i] = py::float_(x).cast<double>();
  }
  if (!ok || !v.allFinite())
    throw InputError(std::string(what) + ": expected a point, three finite numbers (m), got " + std::string(py::repr(p)));
  return v;
}

py::array_t<double> OccupiedWithin(const PyTrial& t, const py::object& point, double radius) {
  const Eigen::Vector3d p = PointOf(point, "occupied_within");
  if (!std::isfinite(radius) || radius < 0 || radius > 100)
    throw InputError("occupied_within: expected a radius in [0, 100] m, got " + std::to_string(radius));
  std::vector<Eigen::Vector3d> pts;
  t.trial().map().OccupiedWithin(p, radius, &pts);
  return Points(pts);
}

double Clearance(const PyTrial& t, const py::object& point, double max_distance) {
  const Eigen::Vector3d p = PointOf(point, "clearance");
  if (!std::isfinite(max_distance) || max_distance < 0 || max_distance > 100)
    throw InputError("clearance: expected max_distance in [0, 100] m, got " + std::to_string(max_distance));
  return t.trial().map().Clearance(p, max_distance);
}

std::string OccupancyAt(const PyTrial& t, const py::object& point) {
  const Eigen::Vector3d p = PointOf(point, "occupancy");
  switch (t.trial().map().OccupancyAt(p)) {
    case safety::Occupancy::kOccupied: return "occupied";
    case safety::Occupancy::kFree: return "free";
    case safety::Occupancy::kUnknown: return "unknown";
  }
  return "unknown";
}

py::dict TrajectoryArrays(const PyTrial& t) {
  const std::vector<TrajectoryRow>& rows = t.trial().Trajectory();
  const py::ssize_t n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> tt(n), p({n, py::ssize_t{3}}), v({n, py::ssize_t{3}}), yaw(n), c(n), od(n);
  py::list state;
  auto mt = tt.mutable_unchecked<1>();
  auto mp = p.mutable_unchecked<2>();
  auto mv = v.mutable_unchecked<2>();
  auto my = yaw.mutable_unchecked<1>();
  auto mc = c.mutable_unchecked<1>();
  auto mo = od.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const TrajectoryRow& r = rows[static_cast<size_t>(i)];
    mt(i) = r.t;
    for (int k = 0; k < 3; ++k) mp(i, k) = r.p[k], mv(i, k) = r.v[k];
    my(i) = r.yaw;
    mc(i) = r.c_stop_min;
    mo(i) = r.obstacle_distance;
    state.append(safety::ToString(r.state));
  }
  py::dict d;
  d["t"] = tt;
  d["position"] = p;
  d["velocity"] = v;
  d["yaw"] = yaw;
  d["c_stop_min"] = c;
  d["obstacle_distance"] = od;
  d["safety_state"] = state;
  return d;
}

py::dict WorldInfo(const PyTrial& t) {
  const World& w = t.trial().world();
  py::dict d;
  d["name"] = w.name;
  d["bounds_min"] = Vec(w.bounds_min);
  d["bounds_max"] = Vec(w.bounds_max);
  d["start"] = Vec(w.start_W);
  d["start_yaw_deg"] = w.start_yaw * kDegPerRad;
  d["goal"] = Vec(w.goal_W);
  d["goal_radius"] = w.goal_radius;
  d["max_time"] = t.trial().config().max_time > 0 ? t.trial().config().max_time : w.max_time;
  d["dt"] = t.trial().dt();
  return d;
}

py::list ParamList() {
  py::list out;
  for (const ParamDecl& p : ParamTable()) {
    py::dict d;
    d["name"] = p.Name();
    d["unit"] = p.unit;
    d["range"] = py::make_tuple(p.lo, p.hi);
    d["meaning"] = p.meaning;
    d["derived"] = p.derived;
    d["expected"] = p.Expected();
    d["default"] = p.derived.empty() ? ParamDefaultText(p) : std::string();
    out.append(d);
  }
  return out;
}

// ---------------------------------------------------------------- batched env core

/// N trials flown in C++ threads per call: the env's batched form. Each env's action is a
/// stick; step(actions, steps) flies every env that is not done `steps` control steps.
struct BatchSpec {
  std::string world;
  safety::Method method = safety::Method::kOn;
  double max_time = 0;
  Overrides overrides;
};

class Batch {
 public:
  Batch(std::vector<BatchSpec> specs, int threads) : specs_(std::move(specs)), threads_(threads) {
    for (size_t i = 0; i < specs_.size(); ++i) Reset(i, i);
  }
  size_t size() const { return trials_.size(); }
  /// A new trial in slot i: the world loaded for `seed` (a forest differs per seed).
  void Reset(size_t i, uint64_t seed) {
    const BatchSpec& b = specs_.at(i);
    const TrialConfig c = MakeTrialConfig(b.world, "env", b.method, seed, b.max_time, b.overrides);
    auto p = std::make_unique<ActionPilot>();
    ActionPilot* raw = p.get();
    auto t = std::make_unique<Trial>(c, std::move(p), WallMicros);
    if (i >= trials_.size()) {
      trials_.resize(i + 1);
      pilots_.resize(i + 1);
    }
    trials_[i] = std::move(t);
    pilots_[i] = raw;
  }
  void Step(const std::vector<StickCommand>& sticks, long steps) {
    for (size_t i = 0; i < trials_.size(); ++i) pilots_[i]->stick = sticks[i];
    const size_t n = trials_.size();
    const size_t k = std::max<size_t>(1, std::min<size_t>(n, static_cast<size_t>(threads_)));
    // Trials cost what they fly (a held one is cheap): each thread takes the next trial.
    std::atomic<size_t> next{0};
    auto work = [&](size_t) {
      for (size_t i = next++; i < n; i = next++)
        for (long s = 0; s < steps && !trials_[i]->Done(); ++s) trials_[i]->Step();
    };
    std::vector<std::thread> pool;
    for (size_t w = 1; w < k; ++w) pool.emplace_back(work, w);
    work(0);
    for (auto& th : pool) th.join();
  }
  Trial& at(size_t i) { return *trials_.at(i); }

  /// The env's numbers for every trial, filled in place (skystop/_env.py: OBS_NAMES):
  /// obs (n, 13), the distance to the goal, the outcome (0 flying, 1 success, 2 collision,
  /// 3 timeout, 4 out of bounds), stops so far, tracking, the supervisor's state and phase.
  struct Arrays {
    py::array_t<double> obs, goal_dist, t, c_stop;
    py::array_t<int> outcome, stops, tracking, state, phase;
  };
  Arrays Fill() {
    const auto n = static_cast<py::ssize_t>(trials_.size());
    Arrays a{py::array_t<double>({n, py::ssize_t{13}}), py::array_t<double>(n), py::array_t<double>(n),
             py::array_t<double>(n), py::array_t<int>(n), py::array_t<int>(n), py::array_t<int>(n),
             py::array_t<int>(n), py::array_t<int>(n)};
    auto o = a.obs.mutable_unchecked<2>();
    auto gd = a.goal_dist.mutable_unchecked<1>(), tt = a.t.mutable_unchecked<1>(), cs = a.c_stop.mutable_unchecked<1>();
    auto oc = a.outcome.mutable_unchecked<1>(), st = a.stops.mutable_unchecked<1>();
    auto tr = a.tracking.mutable_unchecked<1>(), ss = a.state.mutable_unchecked<1>(), ph = a.phase.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < n; ++i) {
      const Trial& t = *trials_[static_cast<size_t>(i)];
      const Eigen::Vector3d& p = t.body().p_W;
      const Eigen::Vector3d g = t.world().goal_W - p;
      const double c = t.supervisor().diagnostics().c_stop_min;
      const double row[13] = {p.x(), p.y(), p.z(), t.body().v_W.x(), t.body().v_W.y(), t.body().v_W.z(),
                              t.vehicle_state().yaw, g.x(), g.y(), g.z(), std::isfinite(c) ? std::min(c, 10.0) : 10.0,
                              static_cast<double>(t.supervisor().state()), t.map().Clearance(p, 5.0)};
      for (int k = 0; k < 13; ++k) o(i, k) = row[k];
      gd(i) = g.norm();
      tt(i) = SnapTime(t.t());
      cs(i) = c;
      const std::string& out = t.Summary().outcome;
      oc(i) = !t.Done() ? 0 : out == "success" ? 1 : out == "collision" ? 2 : out == "timeout" ? 3 : 4;
      st(i) = static_cast<int>(t.Summary().stops.size());
      tr(i) = t.supervisor_output().track ? 1 : 0;
      ss(i) = static_cast<int>(t.supervisor().state());
      ph(i) = static_cast<int>(t.supervisor().phase());
    }
    return a;
  }

 private:
  std::vector<BatchSpec> specs_;
  int threads_;
  std::vector<std::unique_ptr<Trial>> trials_;
  std::vector<ActionPilot*> pilots_;
};

}  // namespace
}  // namespace skystop::python

PYBIND11_MODULE(_skystop, m) {
  using namespace skystop;
  using namespace skystop::python;
  m.doc() = "skystop's engine from Python: trials, observations, the observed map (see help(skystop)).";

  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  input_error.doc() = "Bad input: the message is the one `skystop` prints for the same input "
                      "(file, line, field and what was expected). A subclass of ValueError.";
  static py::exception<PyTrial::PilotFailure> pilot_error(m, "PilotError", PyExc_RuntimeError);
  pilot_error.doc() = "A callable pilot raised, or returned something other than four finite numbers; "
                      "the message names the step, the time and the value. The trial has ended.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const PyTrial::PilotFailure& e) {
      PyErr_SetString(pilot_error.ptr(), e.what());
    }
  });

  m.def("version", [] { return std::string(Version()); }, "The engine's version, as `skystop --version` prints it.");
  m.def("params", &ParamList,
        "Every parameter `overrides` takes (as `skystop params` lists them): a list of dicts with "
        "name ('SECTION.KEY'), unit, range (lo, hi), meaning, derived (non-empty: not settable) and expected.");

  py::class_<Observation>(m, "Observation",
                          "What a pilot sees before a control step (and Trial.obs() between steps). World frame, SI "
                          "units; arrays are fresh copies.")
      .def_readonly("t", &Observation::t, "sim time (s)")
      .def_readonly("step", &Observation::step, "control steps flown so far")
      .def_property_readonly("position", [](const Observation& o) { return Vec(o.body.p_W); }, "true position (m)")
      .def_property_readonly("velocity", [](const Observation& o) { return Vec(o.body.v_W); }, "true velocity (m/s)")
      .def_property_readonly("attitude", [](const Observation& o) {
            return py::make_tuple(o.body.q_WB.w(), o.body.q_WB.x(), o.body.q_WB.y(), o.body.q_WB.z());
          }, "true attitude, body to world, as a quaternion (w, x, y, z)")
      .def_property_readonly("body_rates", [](const Observation& o) { return Vec(o.body.w_B); }, "body rates (rad/s)")
      .def_property_readonly("yaw_deg", [](const Observation& o) { return o.yaw * kDegPerRad; }, "heading (deg)")
      .def_property_readonly("estimate_position", [](const Observation& o) { return Vec(o.estimate.p_W); },
                             "the position the safety module was given at the last step (state faults included)")
      .def_property_readonly("estimate_velocity", [](const Observation& o) { return Vec(o.estimate.v_W); },
                             "the velocity the safety module was given at the last step")
      .def_property_readonly("stick", [](const Observation& o) {
            return py::make_tuple(o.stick.forward, o.stick.left, o.stick.up, o.stick.yaw_rate * kDegPerRad);
          }, "the pilot's last stick: (forward, left, up, yaw_rate_deg), heading frame")
      .def_property_readonly("tracking", [](const Observation& o) { return o.output.track; },
                             "True when the supervisor flew its stop or hold instead of the pilot's command")
      .def_property_readonly("command_velocity", [](const Observation& o) {
            return Vec(o.output.track ? o.output.reference.v_W : o.output.velocity.v_W);
          }, "the velocity the supervisor let through (world frame, m/s): the pilot's, capped, or the stop's reference")
      .def_readonly("safety_state", &Observation::safety_state, "'monitoring' | 'stopping' | 'holding'")
      .def_readonly("phase", &Observation::phase,
                    "finer: free, stopping, await_neutral, neutral_hold, refused, hand_back")
      .def_readonly("c_stop_min", &Observation::c_stop_min, "the least C_stop at the last step (NaN: nothing ahead)")
      .def_property_readonly("c_stop_point", [](const Observation& o) { return Vec(o.c_stop_point); },
                             "the observed point with that C_stop (NaN when none)")
      .def_property_readonly("stop_plan", [](const Observation& o) -> py::object {
            if (o.stop_plan.empty()) return py::none();
            return Points(o.stop_plan);
          }, "while stopping: the stop trajectory sampled, an (N, 3) array; else None")
      .def_property_readonly("goal", [](const Observation& o) { return Vec(o.goal); }, "the goal's centre (m)")
      .def_readonly("goal_radius", &Observation::goal_radius, "m")
      .def_readonly("stops_issued", &Observation::stops_issued, "stops so far")
      .def("__repr__", [](const Observation& o) {
        std::ostringstream s;
        s << "<skystop.Observation t=" << o.t << " position=[" << o.body.p_W.x() << ", " << o.body.p_W.y() << ", "
          << o.body.p_W.z() << "] safety_state=" << o.safety_state << ">";
        return s.str();
      });

  py::class_<Snapshot>(m, "TrialState", "A saved trial (Trial.save()): restore() puts it back.");

  py::class_<PyTrial>(m, "Trial", R"doc(
One trial, stepped from Python.

Trial(world, pilot="operator", safety="on", seed=1, max_time=None, overrides=None, faults=None)

world: a built-in name (forest, warehouse, thicket) or a world file. pilot: a built-in name, a pilot
file, or a callable pilot(obs) -> (forward, left, up, yaw_rate_deg), called once per control step
before it (m/s, m/s, m/s, deg/s, heading frame, as a timeline gives them). safety: off | on |
brake | limiter. overrides: {"safety.beta": 0.25, ...} as --set takes them; faults: {"sensor.dropout":
0.5} as --fault. Bad input raises skystop.InputError with the CLI's message.
)doc")
      .def(py::init<const py::object&, const py::object&, const std::string&, const py::object&, const py::object&,
                    const py::object&, const py::object&>(),
           py::arg("world"), py::arg("pilot") = "operator", py::arg("safety") = "on", py::arg("seed") = 1,
           py::arg("max_time") = py::none(), py::arg("overrides") = py::none(), py::arg("faults") = py::none())
      .def("step", &PyTrial::Step, py::arg("n") = 1,
           "Flies n control steps (fewer if the trial ends); returns how many. A callable pilot that fails "
           "raises skystop.PilotError and ends the trial.")
      .def_property_readonly("done", &PyTrial::Done, "True once the trial has ended")
      .def_property_readonly("t", [](const PyTrial& t) { return SnapTime(t.trial().t()); }, "sim time (s)")
      .def_property_readonly("dt", [](const PyTrial& t) { return t.trial().dt(); }, "control step (s)")
      .def("summary", &PyTrial::Summary,
           "The summary dict (as `skystop run --json`) of the flight so far; outcome 'timeout' until it ends.")
      .def("save", &PyTrial::Save, "A copy of the whole trial state (map, supervisor, pilot and all).")
      .def("restore", &PyTrial::Restore, py::arg("state"),
           "Puts the trial back to a save(): it then flies exactly as it did after that save.")
      .def("obs", &PyTrial::Obs, "The observation as it stands (what the pilot would see next).")
      .def("occupied_within", &OccupiedWithin, py::arg("point"), py::arg("radius"),
           "Centres of the observed map's occupied cells within radius of point: an (N, 3) array.")
      .def("clearance", &Clearance, py::arg("point"), py::arg("max_distance") = 5.0,
           "Distance from point to the nearest occupied cell centre of the observed map (max_distance if none).")
      .def("occupancy", &OccupancyAt, py::arg("point"), "'occupied' | 'free' | 'unknown' in the observed map.")
      .def_property_readonly("resolution", [](const PyTrial& t) { return t.trial().map().Resolution(); },
                             "the observed map's cell edge (m)")
      .def("trajectory", &TrajectoryArrays,
           "The trajectory log (a row every 0.02 s): dict of numpy arrays t, position (N,3), velocity (N,3), yaw, "
           "c_stop_min, obstacle_distance, and a list safety_state.")
      .def_property_readonly("world", &WorldInfo, "The world's name, bounds, start, goal and time limit.");

  m.def("run", &Run, py::arg("world"), py::arg("pilot") = "operator", py::arg("safety") = "on", py::arg("seed") = 1,
        py::arg("max_time") = py::none(), py::arg("overrides") = py::none(), py::arg("faults") = py::none(),
        "One trial to its end: the dict `skystop run --json` prints for the same arguments.");

  py::class_<Batch>(m, "_Batch")
      .def(py::init([](const std::vector<py::object>& worlds, const std::string& safety, const py::object& max_time,
                       const py::object& overrides, const py::object& faults, int threads) {
             std::vector<BatchSpec> specs;
             for (const py::object& w : worlds) {
               BatchSpec b;
               b.world = TextArg(w, "world");
               b.method = app::ParseMode(safety, "safety");
               b.max_time = MaxTimeOf(max_time);
               b.overrides = app::ParseSetsAndFaults(Assignments(overrides, "overrides"), Assignments(faults, "faults"));
               for (const Override& ov : b.overrides)
                 if (ov.section == "operator")
                   throw InputError("overrides: " + ov.Text() + ": operator.* overrides apply only to the operator model");
               specs.push_back(b);
             }
             if (threads < 1 || threads > 256) throw InputError("threads: expected 1 to 256");
             return std::make_unique<Batch>(std::move(specs), threads);
           }))
      .def("reset", [](Batch& b, size_t i, const py::object& seed) { b.Reset(i, SeedOf(seed)); })
      .def("step", [](Batch& b, py::array_t<double, py::array::c_style | py::array::forcecast> a, long steps) {
        if (a.ndim() != 2 || a.shape(0) != static_cast<py::ssize_t>(b.size()) || a.shape(1) != 4)
          throw InputError("step: expected actions of shape (" + std::to_string(b.size()) + ", 4)");
        auto r = a.unchecked<2>();
        std::vector<StickCommand> sticks(b.size());
        for (size_t i = 0; i < b.size(); ++i) {
          const auto k = static_cast<py::ssize_t>(i);
          for (int j = 0; j < 4; ++j)
            if (!std::isfinite(r(k, j))) throw InputError("step: expected finite actions, env " + std::to_string(i));
          sticks[i] = {r(k, 0), r(k, 1), r(k, 2), r(k, 3) / kDegPerRad};
        }
        {
          py::gil_scoped_release nogil;
          b.Step(sticks, steps);
        }
        const Batch::Arrays r2 = b.Fill();
        return py::make_tuple(r2.obs, r2.goal_dist, r2.outcome, r2.stops, r2.tracking, r2.state, r2.phase, r2.t,
                              r2.c_stop);
      })
      .def("fill", [](Batch& b) {
        const Batch::Arrays r2 = b.Fill();
        return py::make_tuple(r2.obs, r2.goal_dist, r2.outcome, r2.stops, r2.tracking, r2.state, r2.phase, r2.t,
                              r2.c_stop);
      })
      .def("size", &Batch::size)
      .def("obs", [](Batch& b, size_t i) { return Observe(b.at(i)); })
      .def("done", [](Batch& b, size_t i) { return b.at(i).Done(); })
      .def("summary", [](Batch& b, size_t i) { return JsonLoads(SummaryJson(b.at(i).SummarySoFar())); })
      .def("outcome", [](Batch& b, size_t i) { return b.at(i).Summary().outcome; })
      .def("refusal", [](Batch& b, size_t i) { return std::string(safety::ToString(b.at(i).supervisor().LastHandBack().reason)); })
      .def("clearance", [](Batch& b, size_t i, double cap) { return b.at(i).map().Clearance(b.at(i).body().p_W, cap); })
      .def("last_stop", [](Batch& b, size_t i) -> py::object {
        const auto& stops = b.at(i).Summary().stops;
        if (stops.empty()) return py::none();
        const safety::StopRecord& r = stops.back().record;
        py::dict d;
        d["t"] = r.t;
        d["speed_mps"] = r.speed_mps;
        d["obstacle_distance_m"] = r.obstacle_distance_m;
        d["angle_deg"] = r.angle_deg;
        d["c_stop"] = r.c_stop;
        d["kind"] = r.kind;
        d["trigger"] = r.trigger;
        return d;
      })
      .def("teleop", [](Batch& b, size_t i) {
        const TeleopParams& t = b.at(i).config().vehicle.teleop;
        return py::make_tuple(t.forward_speed, t.lateral_speed, t.vertical_speed, t.yaw_rate * kDegPerRad);
      })
      .def("seed", [](Batch& b, size_t i) { return b.at(i).config().seed; })
      .def("world", [](Batch& b, size_t i) {
        const World& w = b.at(i).world();
        py::dict d;
        d["goal"] = Vec(w.goal_W);
        d["goal_radius"] = w.goal_radius;
        d["dt"] = b.at(i).dt();
        d["bounds_min"] = Vec(w.bounds_min);
        d["bounds_max"] = Vec(w.bounds_max);
        return d;
      });

#ifdef SKYSTOP_BINARY_PATH
  m.attr("_binary") = SKYSTOP_BINARY_PATH;
#endif
}
