#include "engine/world.h"

#include "engine/text.h"

#include "engine/errors.h"
#include "safety/random.h"
#include "engine/yaml_reader.h"

#include <algorithm>
#include <unordered_map>
#include <cmath>
#include <limits>

namespace skystop {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;
/// The vehicle must fit at the start: its half-width plus a little.
constexpr double kStartClearance = 0.17;

Eigen::Vector3d V3(const Eigen::VectorXd& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

// ---------------------------------------------------------------- geometry

double Obstacle::SignedDistance(const Eigen::Vector3d& p) const {
  switch (type) {
    case Type::kSphere:
      return (p - origin_W).norm() - radius;
    case Type::kCylinder: {
      const double dr = std::hypot(p.x() - origin_W.x(), p.y() - origin_W.y()) - radius;
      const double zc = origin_W.z() + 0.5 * height;
      const double dz = std::fabs(p.z() - zc) - 0.5 * height;
      const double ox = std::max(dr, 0.0), oz = std::max(dz, 0.0);
      return std::sqrt(ox * ox + oz * oz) + std::min(std::max(dr, dz), 0.0);
    }
    case Type::kBox: {
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Eigen::Vector3d d = p - origin_W;
      const Eigen::Vector3d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      const Eigen::Vector3d q = local.cwiseAbs() - 0.5 * size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
  }
  return kInf;
}

void Obstacle::Aabb(Eigen::Vector3d* lo, Eigen::Vector3d* hi) const {
  switch (type) {
    case Type::kSphere:
      *lo = origin_W.array() - radius;
      *hi = origin_W.array() + radius;
      return;
    case Type::kCylinder:
      *lo = origin_W - Eigen::Vector3d(radius, radius, 0);
      *hi = origin_W + Eigen::Vector3d(radius, radius, height);
      return;
    case Type::kBox: {
      const double c = std::fabs(std::cos(yaw)), s = std::fabs(std::sin(yaw));
      const Eigen::Vector3d h(0.5 * (c * size.x() + s * size.y()),
                              0.5 * (s * size.x() + c * size.y()), 0.5 * size.z());
      *lo = origin_W - h;
      *hi = origin_W + h;
      return;
    }
  }
}

namespace {

// Slab test of a ray against an axis-aligned box [lo, hi]; entry distance in *t.
bool RaySlab(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
             const Eigen::Vector3d& hi, double t_max, double* t) {
  double t0 = 0.0, t1 = t_max;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (o[i] < lo[i] || o[i] > hi[i]) return false;
      continue;
    }
    const double inv = 1.0 / d[i];
    double ta = (lo[i] - o[i]) * inv, tb = (hi[i] - o[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  *t = t0;
  return true;
}

}  // namespace

bool Obstacle::Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                       double* t) const {
  switch (type) {
    case Type::kSphere: {
      const Eigen::Vector3d m = o - origin_W;
      const double b = m.dot(d), c = m.squaredNorm() - radius * radius;
      if (c <= 0) {
        *t = 0;
        return true;
      }
      const double disc = b * b - c;
      if (b > 0 || disc < 0) return false;
      const double th = -b - std::sqrt(disc);
      if (th > t_max) return false;
      *t = th;
      return true;
    }
    case Type::kCylinder: {
      const double z0 = origin_W.z(), z1 = origin_W.z() + height;
      const double mx = o.x() - origin_W.x(), my = o.y() - origin_W.y();
      const double a = d.x() * d.x() + d.y() * d.y();
      const double b = mx * d.x() + my * d.y();
      const double c = mx * mx + my * my - radius * radius;
      // Interval where the ray is inside the infinite cylinder.
      double ta, tb;
      if (a < 1e-14) {
        if (c > 0) return false;
        ta = -kInf;
        tb = kInf;
      } else {
        const double disc = b * b - a * c;
        if (disc < 0) return false;
        const double sq = std::sqrt(disc);
        ta = (-b - sq) / a;
        tb = (-b + sq) / a;
      }
      // Interval where the ray is within the slab z0..z1.
      double za, zb;
      if (std::fabs(d.z()) < 1e-14) {
        if (o.z() < z0 || o.z() > z1) return false;
        za = -kInf;
        zb = kInf;
      } else {
        za = (z0 - o.z()) / d.z();
        zb = (z1 - o.z()) / d.z();
        if (za > zb) std::swap(za, zb);
      }
      const double lo = std::max(std::max(ta, za), 0.0), hi = std::min(tb, zb);
      if (lo > hi || lo > t_max) return false;
      *t = lo;
      return true;
    }
    case Type::kBox: {
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Eigen::Vector3d m = o - origin_W;
      const Eigen::Vector3d ol(c * m.x() + s * m.y(), -s * m.x() + c * m.y(), m.z());
      const Eigen::Vector3d dl(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
      return RaySlab(ol, dl, -0.5 * size, 0.5 * size, t_max, t);
    }
  }
  return false;
}

bool World::InBounds(const Eigen::Vector3d& p) const {
  return (p.array() >= bounds_min.array()).all() && (p.array() <= bounds_max.array()).all();
}

// ---------------------------------------------------------------- loading

std::vector<std::string> BuiltinWorlds() { return {"forest", "warehouse", "thicket"}; }

std::string ResolveWorldPath(const std::string& name) {
  if (name.find('/') == std::string::npos && name.find('.') == std::string::npos) {
    const char* env = std::getenv("SKYSTOP_WORLDS");
    const std::string dir = env && *env ? env : SKYSTOP_WORLDS_DIR;
    return ResolveBuiltin(dir, name, "world");
  }
  return name;
}

namespace {

// "" when `name` can be a file-name component and a CSV / JSON field; else what is wrong.
// Controls, format characters and invisible names are refused by the one check (text.h).
std::string NameProblem(const std::string& name) {
  if (name.empty() || name.size() > 80) return "expected a name of 1 to 80 bytes";
  if (name == "." || name == "..") return "expected a name, got '" + name + "'";
  if (name.find_first_of("/\\") != std::string::npos)
    return "expected a name without '/' or '\\' (it becomes part of file names)";
  return skystop::NameProblem(name);
}

Obstacle ReadObstacle(const YamlReader& r, int index) {
  Obstacle o;
  const std::string type = r.String("type");
  if (type == "cylinder") {
    r.RequireKeys({"type", "base", "radius", "height", "tag", "name"});
    o.type = Obstacle::Type::kCylinder;
    o.origin_W = V3(r.Vector("base", 3));
    o.radius = r.PositiveNumber("radius");
    o.height = r.PositiveNumber("height");
  } else if (type == "box") {
    r.RequireKeys({"type", "center", "size", "yaw_deg", "tag", "name"});
    o.type = Obstacle::Type::kBox;
    o.origin_W = V3(r.Vector("center", 3));
    o.size = V3(r.Vector("size", 3));
    if ((o.size.array() <= 0).any())
      r.Fail("size", "expected three positive edge lengths");
    o.yaw = r.Number("yaw_deg", 0.0) * kDeg;
  } else if (type == "sphere") {
    r.RequireKeys({"type", "center", "radius", "tag", "name"});
    o.type = Obstacle::Type::kSphere;
    o.origin_W = V3(r.Vector("center", 3));
    o.radius = r.PositiveNumber("radius");
  } else {
    r.Fail("type", "expected cylinder, box or sphere, got '" + type + "'");
  }
  o.tag = r.String("tag", type);
  o.name = r.String("name", type + "#" + std::to_string(index));
  if (const std::string bad = NameProblem(o.name); !bad.empty()) r.Fail("name", bad);
  return o;
}

/// Procedural forest: trunks placed by seeded rejection sampling with a minimum gap.
// The trunks a forest generator asks for (its count, or density x area, times the density
// scale), computed in double and checked against the cap before any conversion: a density of
// 1e300, or a region of +-1.7e308 (an infinite area), used to round to a negative count.
long long TrunkCount(const YamlReader& r, const YamlReader& region, const Eigen::VectorXd& lo,
                     const Eigen::VectorXd& hi, double density_scale) {
  const double dx = hi[0] - lo[0], dy = hi[1] - lo[1];
  if (!std::isfinite(dx) || !std::isfinite(dy))
    region.Fail("max", "expected a region whose sides are finite numbers of metres, got sides of " +
                           std::to_string(dx) + " x " + std::to_string(dy));
  double want = 0;
  const char* field = "count";
  if (r.Has("count")) {
    const long long given = r.Integer("count", 0);
    if (given < 0) r.Fail("count", "expected a number of trunks >= 0");
    want = static_cast<double>(given) * density_scale;
  } else {
    const double density = r.Number("density");
    if (density < 0) r.Fail("density", "expected trunks per square metre >= 0");
    const double base = density * (dx * dy);
    field = "density";
    if (!(base <= 1e15))  // inf and 1e300 included; then rounded as a count (as before)
      r.Fail(field, "expected at most " + std::to_string(kMaxObstacles) + " trunks, got a density of " +
                        std::to_string(density) + " over " + std::to_string(dx * dy) + " m^2");
    want = static_cast<double>(std::llround(base)) * density_scale;
  }
  // The generator's gap test is quadratic: 100000 trunks with min_gap 0 ran for minutes.
  if (!(want <= kMaxObstacles + 0.5))
    r.Fail(field, "expected at most " + std::to_string(kMaxObstacles) +
                      " trunks (after the density scale), got a forest of " + std::to_string(want) + " trunks");
  return std::llround(want);
}

void GenerateForest(const YamlReader& r, uint64_t trial_seed, double density_scale, const World& w,
                    std::vector<Obstacle>* out) {
  // Long (94 lines) because: reads and checks every forest-generator field (one line each, each with
  // its own message), then places the trunks.
  r.RequireKeys({"type", "seed", "fixed", "region", "density", "radius", "height", "min_gap",
                 "keep_clear", "count", "base_z"});
  const uint64_t seed = static_cast<uint64_t>(r.Integer("seed", 0));
  const bool fixed = r.Bool("fixed", false);
  const YamlReader region = r.Child("region");
  region.RequireKeys({"min", "max"});
  const Eigen::VectorXd lo = region.Vector("min", 2), hi = region.Vector("max", 2);
  if ((hi.array() <= lo.array()).any()) region.Fail("max", "expected max > min on both axes");
  const long long count = TrunkCount(r, region, lo, hi, density_scale);
  // And so is the world in all: 40 generators of 20000 trunks ran for minutes.
  if (count + static_cast<long long>(out->size()) > kMaxObstacles)
    r.Fail("count", "expected at most " + std::to_string(kMaxObstacles) + " obstacles in the world, explicit and generated (" +
                        std::to_string(out->size()) + " before this generator, " + std::to_string(count) + " here)");
  double rmin = 0.15, rmax = 0.35;
  if (r.Has("radius")) {
    const YamlReader rr = r.Child("radius");
    if (rr.IsSequence()) {
      const Eigen::VectorXd v = rr.AsVector(2);
      rmin = v[0];
      rmax = v[1];
    } else {
      rmin = rmax = rr.AsNumber();
    }
    if (!(rmin > 0) || rmax < rmin) r.Fail("radius", "expected a positive radius or [min, max]");
  }
  double hmin = 8, hmax = 8;
  if (r.Has("height")) {
    const YamlReader hr = r.Child("height");
    if (hr.IsSequence()) {
      const Eigen::VectorXd v = hr.AsVector(2);
      hmin = v[0];
      hmax = v[1];
    } else {
      hmin = hmax = hr.AsNumber();
    }
    if (!(hmin > 0) || hmax < hmin) r.Fail("height", "expected a positive height or [min, max]");
  }
  const double gap = r.NonNegative("min_gap", 1.0);
  const double base_z = r.Number("base_z", 0.0);
  std::vector<Eigen::Vector2d> clear_pts;
  double clear_r = 0;
  if (r.Has("keep_clear")) {
    const YamlReader kc = r.Child("keep_clear");
    kc.RequireKeys({"points", "radius"});
    const YamlReader pts = kc.Child("points");
    for (size_t i = 0; i < pts.Size(); ++i) {
      const Eigen::VectorXd v = pts.At(i).AsVector(2);
      clear_pts.emplace_back(v[0], v[1]);
    }
    clear_r = kc.PositiveNumber("radius");
  }
  // Start and goal are always kept clear, so that no seed makes an unflyable forest.
  const double auto_clear = 1.5;
  Rng rng(fixed ? seed : MixSeed(seed, trial_seed));
  std::vector<Obstacle> trunks;
  // The placed trunks by cell of a grid whose edge is the farthest a conflicting centre can
  // be (2 rmax + gap), so the gap test looks at 3 x 3 cells, not every trunk: a region too
  // small for its count (9,000 trunks at 1 m gaps in 1,800 m^2) tried 1.8 M candidates
  // against thousands of trunks each, for minutes. The same test, the same trunks.
  const double extent = std::max(hi[0] - lo[0], hi[1] - lo[1]);
  const double cell = std::max(2.0 * rmax + gap, extent * 1e-6);
  std::unordered_map<long long, std::vector<int>> grid;
  auto key = [&](long long ix, long long iy) { return ix * 4000037LL + iy; };
  const long long max_attempts = 200 * std::max<long long>(count, 1);
  for (long long a = 0; a < max_attempts && static_cast<long long>(trunks.size()) < count; ++a) {
    const Eigen::Vector2d c(rng.Uniform(lo[0], hi[0]), rng.Uniform(lo[1], hi[1]));
    const double rad = rng.Uniform(rmin, rmax);
    const double h = rng.Uniform(hmin, hmax);
    bool ok = true;
    for (const auto& p : clear_pts)
      if ((c - p).norm() < clear_r + rad) ok = false;
    for (const Eigen::Vector3d& p : {w.start_W, w.goal_W})
      if ((c - p.head<2>()).norm() < auto_clear + rad) ok = false;
    const long long ix = static_cast<long long>(std::floor((c.x() - lo[0]) / cell));
    const long long iy = static_cast<long long>(std::floor((c.y() - lo[1]) / cell));
    for (long long jx = ix - 1; ok && jx <= ix + 1; ++jx)
      for (long long jy = iy - 1; ok && jy <= iy + 1; ++jy) {
        const auto it = grid.find(key(jx, jy));
        if (it == grid.end()) continue;
        for (const int i : it->second)
          if ((c - trunks[i].origin_W.head<2>()).norm() < rad + trunks[i].radius + gap) ok = false;
      }
    if (!ok) continue;
    grid[key(ix, iy)].push_back(static_cast<int>(trunks.size()));
    Obstacle o;
    o.type = Obstacle::Type::kCylinder;
    o.origin_W = Eigen::Vector3d(c.x(), c.y(), base_z);
    o.radius = rad;
    o.height = h;
    o.tag = "trunk";
    trunks.push_back(o);
  }
  for (auto& t : trunks) {
    t.name = "trunk#" + std::to_string(out->size());
    out->push_back(t);
  }
}

}  // namespace

World LoadWorld(const std::string& name_or_path, uint64_t seed) { return LoadWorld(name_or_path, seed, {}); }

bool HasForestGenerator(const World& w) { return w.forest_generators > 0; }

World LoadWorld(const std::string& name_or_path, uint64_t seed, const WorldOptions& options) {
  if (!(options.forest_density >= 0.0 && options.forest_density <= 10.0))
    throw InputError("forest density: expected a scale in [0, 10], got " + std::to_string(options.forest_density));
  const std::string file = ResolveWorldPath(name_or_path);
  const YamlReader r(YamlReader::LoadFile(file), file);
  r.RequireKeys({"name", "bounds", "start", "goal", "max_time", "obstacles", "generators",
                 "description", "route"});
  World w;
  w.source = file;
  w.name = r.String("name");
  // The name becomes part of file names (experiment tracks, falsify cases) and CSV and JSON
  // fields: valid UTF-8, printable, no path separator, 1-80 bytes.
  if (const std::string bad = NameProblem(w.name); !bad.empty()) r.Fail("name", bad);
  const YamlReader b = r.Child("bounds");
  b.RequireKeys({"min", "max"});
  w.bounds_min = V3(b.Vector("min", 3));
  w.bounds_max = V3(b.Vector("max", 3));
  if ((w.bounds_max.array() <= w.bounds_min.array()).any())
    b.Fail("max", "expected max > min on every axis");
  const YamlReader s = r.Child("start");
  s.RequireKeys({"position", "yaw_deg"});
  w.start_W = V3(s.Vector("position", 3));
  w.start_yaw = s.Number("yaw_deg", 0.0) * kDeg;
  if (!w.InBounds(w.start_W)) s.Fail("position", "the start is outside the bounds");
  if (w.start_W.z() < kStartClearance)
    s.Fail("position", "the start is too close to the ground (z >= 0.17 m expected)");
  const YamlReader g = r.Child("goal");
  g.RequireKeys({"position", "radius"});
  w.goal_W = V3(g.Vector("position", 3));
  w.goal_radius = g.PositiveNumber("radius");
  if (!w.InBounds(w.goal_W)) g.Fail("position", "the goal is outside the bounds");
  // A start inside the goal sphere would be a "success" at the first step.
  if ((w.start_W - w.goal_W).norm() <= w.goal_radius)
    g.Fail("radius", "expected the start outside the goal sphere (the start is " +
                         std::to_string((w.start_W - w.goal_W).norm()) + " m from its centre)");
  if (r.Has("max_time")) {
    w.max_time = r.PositiveNumber("max_time");
    if (w.max_time > kMaxFlightTime)
      r.Fail("max_time", "expected at most " + std::to_string(static_cast<int>(kMaxFlightTime)) + " s");
  }

  if (r.Has("route")) {
    const YamlReader route = r.Child("route");
    for (size_t i = 0; i < route.Size(); ++i) {
      const Eigen::Vector3d p = V3(route.At(i).AsVector(3));
      if (!w.InBounds(p)) route.At(i).FailHere("the route point is outside the bounds");
      w.route.push_back(p);
    }
  }
  if (r.Has("obstacles")) {
    const YamlReader obs = r.Child("obstacles");
    // 700k explicit obstacles loaded for minutes: 20000 is a large warehouse many times over.
    if (obs.Size() > static_cast<size_t>(kMaxObstacles))
      r.Fail("obstacles", "expected at most " + std::to_string(kMaxObstacles) + " obstacles, got " + std::to_string(obs.Size()));
    for (size_t i = 0; i < obs.Size(); ++i) w.obstacles.push_back(ReadObstacle(obs.At(i), int(i)));
  }
  if (r.Has("generators")) {
    const YamlReader gens = r.Child("generators");
    for (size_t i = 0; i < gens.Size(); ++i) {
      const YamlReader gr = gens.At(i);
      const std::string type = gr.String("type");
      if (type == "forest") {
        GenerateForest(gr, seed, options.forest_density, w, &w.obstacles);
        ++w.forest_generators;
      }
      else
        gr.Fail("type", "expected a generator type: forest, got '" + type + "'");
    }
  }
  // Start and goal must be in free space (checked after generators, which keep them clear).
  for (const Obstacle& o : w.obstacles) {
    if (o.SignedDistance(w.start_W) < kStartClearance)
      s.Fail("position", "the start is inside or touching obstacle " + o.name +
                             " (the vehicle needs 0.17 m of clearance)");
    if (o.SignedDistance(w.goal_W) < 0)
      g.Fail("position", "the goal is inside obstacle " + o.name);
  }
  return w;
}

// ---------------------------------------------------------------- index

WorldIndex::WorldIndex(const World& world, double cell) : world_(&world), cell_(cell) {
  lo_ = world.bounds_min.head<2>() - Eigen::Vector2d(1, 1);
  const Eigen::Vector2d hi = world.bounds_max.head<2>() + Eigen::Vector2d(1, 1);
  // Huge arenas get coarser buckets: at most about a million of them.
  cell_ = std::max(cell_, std::sqrt((hi.x() - lo_.x()) * (hi.y() - lo_.y()) / 1e6));
  nx_ = std::max(1, static_cast<int>(std::ceil((hi.x() - lo_.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi.y() - lo_.y()) / cell_)));
  buckets_.assign(static_cast<size_t>(nx_) * ny_, {});
  for (int i = 0; i < static_cast<int>(world.obstacles.size()); ++i) {
    Eigen::Vector3d a, b;
    world.obstacles[i].Aabb(&a, &b);
    const int x0 = std::clamp(static_cast<int>(std::floor((a.x() - lo_.x()) / cell_)), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((b.x() - lo_.x()) / cell_)), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((a.y() - lo_.y()) / cell_)), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((b.y() - lo_.y()) / cell_)), 0, ny_ - 1);
    for (int x = x0; x <= x1; ++x)
      for (int y = y0; y <= y1; ++y) buckets_[static_cast<size_t>(y) * nx_ + x].push_back(i);
  }
  stamp_.assign(world.obstacles.size(), 0);
}

double WorldIndex::NearestDistance(const Eigen::Vector3d& p, int* which) const {
  double best = kInf;
  int best_i = -1;
  const int cx = static_cast<int>(std::floor((p.x() - lo_.x()) / cell_));
  const int cy = static_cast<int>(std::floor((p.y() - lo_.y()) / cell_));
  ++epoch_;
  const int max_ring = std::max(nx_, ny_) + 1;
  for (int ring = 0; ring <= max_ring; ++ring) {
    // Every cell in this ring is at least (ring - 1) * cell_ away in x-y.
    if (ring > 0 && (ring - 1) * cell_ > best) break;
    for (int x = cx - ring; x <= cx + ring; ++x) {
      for (int y = cy - ring; y <= cy + ring; ++y) {
        if (std::max(std::abs(x - cx), std::abs(y - cy)) != ring) continue;
        if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
        for (int i : buckets_[static_cast<size_t>(y) * nx_ + x]) {
          if (stamp_[i] == epoch_) continue;
          stamp_[i] = epoch_;
          const double d = world_->obstacles[i].SignedDistance(p);
          if (d < best) {
            best = d;
            best_i = i;
          }
        }
      }
    }
  }
  if (which) *which = best_i;
  return best;
}

bool WorldIndex::Raycast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                         double* t_hit) const {
  double best = kInf;
  if (d.z() < -1e-12) {
    const double tg = -o.z() / d.z();
    if (tg >= 0 && tg <= t_max) best = tg;
  }
  ++epoch_;
  // 2-D DDA over the bucket grid along the ray's x-y projection.
  double gx = (o.x() - lo_.x()) / cell_, gy = (o.y() - lo_.y()) / cell_;
  int x = static_cast<int>(std::floor(gx)), y = static_cast<int>(std::floor(gy));
  const double dx = d.x(), dy = d.y();
  const int sx = dx > 0 ? 1 : -1, sy = dy > 0 ? 1 : -1;
  const double inf = kInf;
  const double tdx = std::fabs(dx) > 1e-12 ? cell_ / std::fabs(dx) : inf;
  const double tdy = std::fabs(dy) > 1e-12 ? cell_ / std::fabs(dy) : inf;
  double tx = std::fabs(dx) > 1e-12 ? ((dx > 0 ? (x + 1 - gx) : (gx - x)) * cell_) / std::fabs(dx) : inf;
  double ty = std::fabs(dy) > 1e-12 ? ((dy > 0 ? (y + 1 - gy) : (gy - y)) * cell_) / std::fabs(dy) : inf;
  double t_cell_start = 0.0;
  const double limit = std::min(t_max, best);
  while (t_cell_start <= std::min(limit, best)) {
    if (x >= 0 && y >= 0 && x < nx_ && y < ny_) {
      for (int i : buckets_[static_cast<size_t>(y) * nx_ + x]) {
        if (stamp_[i] == epoch_) continue;
        stamp_[i] = epoch_;
        double th;
        if (world_->obstacles[i].Raycast(o, d, std::min(t_max, best), &th) && th < best) best = th;
      }
    } else if ((x < 0 && sx < 0) || (y < 0 && sy < 0) || (x >= nx_ && sx > 0) ||
               (y >= ny_ && sy > 0)) {
      break;  // left the grid for good
    }
    // Advance to the next cell.
    if (tx < ty) {
      t_cell_start = tx;
      tx += tdx;
      x += sx;
    } else {
      t_cell_start = ty;
      ty += tdy;
      y += sy;
    }
    if (!std::isfinite(t_cell_start)) break;
  }
  if (best <= t_max) {
    *t_hit = best;
    return true;
  }
  return false;
}

}  // namespace skystop
