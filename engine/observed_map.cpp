#include "engine/observed_map.h"

#include "engine/errors.h"
#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace skystop {

/// The occupied cell centres, in insertion order (for drawing and the reference test).
struct ObservedMap::Cloud {
  std::vector<Eigen::Vector3f> pts;
};

struct ObservedMap::NearCache {
  std::mutex mutex;  // queries on one map may run concurrently
  bool valid = false;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0;
  std::vector<float> xyz;  ///< the centres within radius of centre, x y z each, blocks' order
};

void ObservedMap::ForgetNear() {
  if (!near_) near_ = std::make_unique<NearCache>();
  near_->valid = false;
}

namespace {
constexpr int kB = 16;  // block edge in cells
inline uint64_t BlockKey(int bx, int by, int bz) {
  return (uint64_t(uint32_t(bx + (1 << 20))) << 42) | (uint64_t(uint32_t(by + (1 << 20))) << 21) |
         uint64_t(uint32_t(bz + (1 << 20)));
}
/// Dense block grids up to this many pointers (128 MB of address space, zero pages until a
/// block is stored); larger regions look blocks up in a hash map.
constexpr long kMaxGridBlocks = long(1) << 24;
/// The same for the cubes' "nothing to do" bits (128 MB).
constexpr long kMaxDoneBits = long(1) << 30;

/// int(std::floor(x)) for |x| < 2^31, without a libm call (this build has no SSE4.1 round).
inline int FloorInt(double x) {
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i));
}

/// std::min and std::max of doubles, exactly (same operand returned on ties), without a
/// branch: (b < a) ? b : a and (a < b) ? b : a.
inline double MinOf(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_min_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
  return std::min(a, b);
#endif
}
inline double MaxOf(double a, double b) {
#if defined(__SSE2__)
  return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
  return std::max(a, b);
#endif
}
/// std::clamp(v, lo, hi) for ints, lo <= hi, as selects.
inline int ClampInt(int v, int lo, int hi) {
  v = v < hi ? v : hi;
  return v > lo ? v : lo;
}

/// kRangeBits[axis][lo][hi]: the bits of the cells of a 4^3 cube whose coordinate along axis
/// is in [lo, hi] (cell (x, y, z) is bit (z * 4 + y) * 4 + x).
struct RangeBits {
  uint64_t v[3][4][4] = {};
  constexpr RangeBits() {
    for (int axis = 0; axis < 3; ++axis)
      for (int lo = 0; lo < 4; ++lo)
        for (int hi = lo; hi < 4; ++hi)
          for (int bit = 0; bit < 64; ++bit) {
            const int c = (bit >> (2 * axis)) & 3;
            if (c >= lo && c <= hi) v[axis][lo][hi] |= uint64_t(1) << bit;
          }
  }
  constexpr const uint64_t (&operator[](int axis) const)[4][4] { return v[axis]; }
};
constexpr RangeBits kRangeBits;

/// The squared distance from q to (x, y, z) as nanoflann's L2_Simple_Adaptor sums it: in
/// float, x then y then z (the map's queries answer exactly as its KD-tree did).
inline float SquaredDistance(const float q[3], float x, float y, float z) {
  const float dx = q[0] - x, dy = q[1] - y, dz = q[2] - z;
  float d2 = dx * dx;
  d2 += dy * dy;
  d2 += dz * dz;
  return d2;
}

/// Bits set in x (inline: without -mpopcnt the builtin is a library call).
inline int PopCount(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}
}  // namespace

void ObservedMap::FreeDeleter::operator()(void* p) const { std::free(p); }

ObservedMap::ObservedMap(double res, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         bool eager_tree, double carve_range)
    : res_(res), eager_tree_(eager_tree), carve_range_(carve_range) {
  for (int i = 0; i < 3; ++i) {
    lo_cell_[i] = static_cast<int>(std::floor((lo[i] - 1.0) / res));
    hi_cell_[i] = static_cast<int>(std::floor((hi[i] + 1.0) / res));
  }
  lo_clip_ = lo_cell_.cast<double>();
  hi_clip_ = (hi_cell_.array() + 1).cast<double>() - 1e-9;
  long n = 1;
  for (int i = 0; i < 3; ++i) {
    cube_min_[i] = (lo_cell_[i] + 3) >> 2;  // ceil(lo / 4): the first cube whose first cell is in
    block_lo_[i] = lo_cell_[i] >> 4;
    n *= std::max(1, (hi_cell_[i] >> 4) - block_lo_[i] + 1);
  }
  if (n <= kMaxGridBlocks) {
    grid_count_ = n;
    grid_.reset(static_cast<Block**>(std::calloc(size_t(n), sizeof(Block*))));
    grid_nx_ = (hi_cell_.x() >> 4) - block_lo_.x() + 1;
    grid_nxy_ = grid_nx_ * ((hi_cell_.y() >> 4) - block_lo_.y() + 1);
  }
  long cubes = 1;
  for (int i = 0; i < 3; ++i) {
    cube_lo_[i] = lo_cell_[i] >> 2;
    cube_n_[i] = std::max(0, (hi_cell_[i] >> 2) - cube_lo_[i] + 1);
    cubes *= cube_n_[i];
  }
  if (cubes > 0 && cubes <= kMaxDoneBits) {
    done_words_ = (cubes + 63) / 64;
    done_.reset(static_cast<uint64_t*>(std::calloc(size_t((cubes + 63) / 64), sizeof(uint64_t))));
    cube_nx_ = cube_n_.x();
    cube_nxy_ = long(cube_n_.x()) * cube_n_.y();
    // The cubes whose first cell is outside the region (a layer at the low faces, when lo is
    // not a multiple of 4): rays skip them, as they always have.
    for (int i = 0; i < 3; ++i) {
      if (cube_lo_[i] >= cube_min_[i]) continue;
      int c[3];
      const int j = (i + 1) % 3, k = (i + 2) % 3;
      c[i] = cube_lo_[i];
      for (c[j] = cube_lo_[j]; c[j] < cube_lo_[j] + cube_n_[j]; ++c[j])
        for (c[k] = cube_lo_[k]; c[k] < cube_lo_[k] + cube_n_[k]; ++c[k]) SetCubeDone(c[0], c[1], c[2]);
    }
  }
  cloud_ = std::make_unique<Cloud>();
  near_ = std::make_unique<NearCache>();
  tree_ = std::make_unique<octomap::OcTree>(res);
}

ObservedMap::~ObservedMap() = default;
ObservedMap::ObservedMap(ObservedMap&&) noexcept = default;
ObservedMap& ObservedMap::operator=(ObservedMap&&) noexcept = default;

const std::vector<Eigen::Vector3f>& ObservedMap::OccupiedCentres() const { return cloud_->pts; }

ObservedMap::ObservedMap(const ObservedMap& other) : MapQuery(other) { CopyFrom(other); }

ObservedMap& ObservedMap::operator=(const ObservedMap& other) {
  if (this != &other) CopyFrom(other);
  return *this;
}

void ObservedMap::CopyFrom(const ObservedMap& o) {
  res_ = o.res_;
  eager_tree_ = o.eager_tree_;
  carve_range_ = o.carve_range_;
  lo_cell_ = o.lo_cell_;
  hi_cell_ = o.hi_cell_;
  lo_clip_ = o.lo_clip_;
  hi_clip_ = o.hi_clip_;
  cube_min_ = o.cube_min_;
  block_lo_ = o.block_lo_;
  grid_nx_ = o.grid_nx_;
  grid_nxy_ = o.grid_nxy_;
  grid_count_ = o.grid_count_;
  cube_lo_ = o.cube_lo_;
  cube_n_ = o.cube_n_;
  cube_nx_ = o.cube_nx_;
  cube_nxy_ = o.cube_nxy_;
  done_words_ = o.done_words_;
  // The blocks, shared (copy on write), and their lookup: the hash map as it is, or the
  // grid (zero pages but where a block is: the same pointers, set block by block).
  blocks_ = o.blocks_;
  block_hash_ = o.block_hash_;
  grid_.reset();
  if (o.grid_) {
    grid_.reset(static_cast<Block**>(std::calloc(size_t(grid_count_), sizeof(Block*))));
    for (const auto& b : blocks_) SetBlockPointer(b.get());
  }
  done_.reset();
  if (o.done_) {
    done_.reset(static_cast<uint64_t*>(std::malloc(size_t(done_words_) * sizeof(uint64_t))));
    std::copy(o.done_.get(), o.done_.get() + done_words_, done_.get());
  }
  free_count_ = o.free_count_;
  if (!cloud_) cloud_ = std::make_unique<Cloud>();
  cloud_->pts = o.cloud_->pts;
  ForgetNear();
  tree_ = std::make_unique<octomap::OcTree>(*o.tree_);
  tree_dirty_ = o.tree_dirty_;
}


bool ObservedMap::InRegion(int x, int y, int z) const {
  return x >= lo_cell_.x() && y >= lo_cell_.y() && z >= lo_cell_.z() && x <= hi_cell_.x() &&
         y <= hi_cell_.y() && z <= hi_cell_.z();
}

// Cell layout inside a block: 64 cubes of 4^3 cells, one 64-bit word per cube, so that a
// ray can skip a whole cube whose cells are all known with one test.
inline int CubeIndex(int x, int y, int z) {
  return ((((z & 15) >> 2) * 4 + ((y & 15) >> 2)) * 4 + ((x & 15) >> 2));
}
inline int CellIndex(int x, int y, int z) {
  return CubeIndex(x, y, z) * 64 + (((z & 3) * 4 + (y & 3)) * 4 + (x & 3));
}

inline ObservedMap::Block* ObservedMap::FindBlock(int bx, int by, int bz) const {
  if (grid_) {
    return grid_[(bz - block_lo_.z()) * grid_nxy_ + (by - block_lo_.y()) * grid_nx_ +
                 (bx - block_lo_.x())];
  }
  const auto it = block_hash_.find(BlockKey(bx, by, bz));
  return it == block_hash_.end() ? nullptr : it->second;
}

void ObservedMap::SetCubeDone(int cx, int cy, int cz) {
  if (!done_) return;
  const long i = (cz - cube_lo_.z()) * cube_nxy_ + (cy - cube_lo_.y()) * cube_nx_ + (cx - cube_lo_.x());
  done_[i >> 6] |= uint64_t(1) << (i & 63);
}

ObservedMap::Block* ObservedMap::CreateBlock(int bx, int by, int bz) {
  blocks_.push_back(std::make_shared<Block>());
  Block* b = blocks_.back().get();
  b->bx = bx;
  b->by = by;
  b->bz = bz;
  b->slot = static_cast<int>(blocks_.size() - 1);
  SetBlockPointer(b);
  return b;
}

void ObservedMap::SetBlockPointer(Block* b) {
  if (grid_) {
    grid_[(b->bz - block_lo_.z()) * grid_nxy_ + (b->by - block_lo_.y()) * grid_nx_ + (b->bx - block_lo_.x())] = b;
  } else {
    block_hash_[BlockKey(b->bx, b->by, b->bz)] = b;
  }
}

ObservedMap::Block* ObservedMap::Writable(Block* b) {
  std::shared_ptr<Block>& owner = blocks_[static_cast<size_t>(b->slot)];
  if (owner.use_count() == 1) return b;
  owner = std::make_shared<Block>(*b);
  SetBlockPointer(owner.get());
  return owner.get();
}

uint8_t ObservedMap::CellStateConst(int x, int y, int z) const {
  if (!InRegion(x, y, z)) return 0;
  const Block* b = FindBlock(x >> 4, y >> 4, z >> 4);
  if (!b) return 0;
  const int i = CellIndex(x, y, z);
  if (!((b->known[i >> 6] >> (i & 63)) & 1)) return 0;
  return ((b->occ[i >> 6] >> (i & 63)) & 1) ? 2 : 1;
}

void ObservedMap::MarkOccupied(int x, int y, int z, MapUpdateStats* st) {
  if (!InRegion(x, y, z)) return;
  Block* b = FindBlock(x >> 4, y >> 4, z >> 4);
  if (!b) b = CreateBlock(x >> 4, y >> 4, z >> 4);
  const int i = CellIndex(x, y, z);
  const uint64_t bit = uint64_t(1) << (i & 63);
  if (b->occ[i >> 6] & bit) return;  // occupied stays occupied: the world is static
  b = Writable(b);
  if (b->known[i >> 6] & bit) --free_count_;
  b->known[i >> 6] |= bit;
  b->occ[i >> 6] |= bit;
  if (b->known[i >> 6] == ~uint64_t(0)) {
    b->full |= uint64_t(1) << (i >> 6);
    SetCubeDone(x >> 2, y >> 2, z >> 2);
  }
  ++st->new_occupied;
  const Eigen::Vector3f centre(float((x + 0.5) * res_), float((y + 0.5) * res_),
                               float((z + 0.5) * res_));
  cloud_->pts.push_back(centre);
  if (eager_tree_) tree_->updateNode(octomap::point3d(centre.x(), centre.y(), centre.z()), true, true);
  tree_dirty_ = true;
}

namespace {

/// Clips the segment a + s (b - a), s in [0, 1], to the box [lo, hi + 1) (cell units).
bool ClipSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& lo,
                 const Eigen::Vector3d& hi, double* s0, double* s1) {
  *s0 = 0;
  *s1 = 1;
  const Eigen::Vector3d d = b - a;
  for (int i = 0; i < 3; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (a[i] < lo[i] || a[i] >= hi[i]) return false;
      continue;
    }
    const double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    // if (ta > tb) swap(ta, tb); s0 = max(s0, ta); s1 = min(s1, tb), without branches (the
    // sign of d is a coin toss from ray to ray).
    *s0 = MaxOf(*s0, MinOf(tb, ta));
    *s1 = MinOf(*s1, MaxOf(tb, ta));
  }
  return *s0 <= *s1;
}

}  // namespace

namespace {

/// Three parameters t_x, t_y, t_z of a DDA and the choice of the axis to step:
///   axis = t_x < t_y ? x : y;  if (t_z < t[axis]) axis = z;
/// made without branches (a third of such branches are mispredicted, and the loop-carried
/// dependency through an index array costs as much): three comparisons in parallel, the
/// selection as bit masks, the step as a masked add (t + 0.0 == t for the axes not taken).
#if defined(__SSE2__)
struct Dda3 {
  __m128d tx, ty, tz, dx, dy, dz;
  Dda3(const double t[3], const double d[3])
      : tx(_mm_set_sd(t[0])), ty(_mm_set_sd(t[1])), tz(_mm_set_sd(t[2])),
        dx(_mm_set_sd(d[0])), dy(_mm_set_sd(d[1])), dz(_mm_set_sd(d[2])) {}
  __m128d sel_x, sel_y, sel_z;
  /// Chooses the axis; returns t[axis].
  double Choose() {
    const __m128d xy = _mm_cmplt_sd(tx, ty), zx = _mm_cmplt_sd(tz, tx), zy = _mm_cmplt_sd(tz, ty);
    const __m128d ones = _mm_castsi128_pd(_mm_set1_epi32(-1));
    sel_x = _mm_andnot_pd(zx, xy);
    sel_y = _mm_andnot_pd(_mm_or_pd(xy, zy), ones);
    sel_z = _mm_andnot_pd(_mm_or_pd(sel_x, sel_y), ones);
    return _mm_cvtsd_f64(_mm_or_pd(_mm_or_pd(_mm_and_pd(sel_x, tx), _mm_and_pd(sel_y, ty)),
                                   _mm_and_pd(sel_z, tz)));
  }
  /// 0, 1 or 2: the chosen axis.
  int Axis() const { return (_mm_movemask_pd(sel_y) & 1) + 2 * (_mm_movemask_pd(sel_z) & 1); }
  /// 1 when the chosen axis is x (y, z), else 0.
  int TookX() const { return _mm_movemask_pd(sel_x) & 1; }
  int TookY() const { return _mm_movemask_pd(sel_y) & 1; }
  int TookZ() const { return _mm_movemask_pd(sel_z) & 1; }
  /// t[axis] += d[axis].
  void Step() {
    tx = _mm_add_sd(tx, _mm_and_pd(sel_x, dx));
    ty = _mm_add_sd(ty, _mm_and_pd(sel_y, dy));
    tz = _mm_add_sd(tz, _mm_and_pd(sel_z, dz));
  }
};
#else
struct Dda3 {
  double t[3], d[3];
  int axis = 0;
  Dda3(const double t_[3], const double d_[3]) : t{t_[0], t_[1], t_[2]}, d{d_[0], d_[1], d_[2]} {}
  double Choose() {
    axis = t[0] < t[1] ? 0 : 1;
    axis = t[2] < t[axis] ? 2 : axis;
    return t[axis];
  }
  int Axis() const { return axis; }
  int TookX() const { return axis == 0; }
  int TookY() const { return axis == 1; }
  int TookZ() const { return axis == 2; }
  void Step() { t[axis] += d[axis]; }
};
#endif

}  // namespace

/// One ray's constants for the walks (cell units).
struct ObservedMap::Ray {
  double a[3], d[3];
  int step[3], up[3];      ///< step: sign of d; up: d > 0
  double ft_delta[3];      ///< fine t_delta: 1 / |d| (inf along an axis d does not move)
  double widen[3];         ///< 1e-6 cells along the ray, per axis
  int sub_step[3];         ///< bit offset of a unit step inside a cube: x 1, y 4, z 16
  int end_cube[3], end_sub;
  bool end_inside, include_end;
};

void ObservedMap::CarveRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool include_end,
                           MapUpdateStats* st) {
  // Long (119 lines) because: the map update's inner loop: its fast and checked walks share a dozen
  // per-ray locals, kept in one frame so they stay in registers.
  // Two-level Amanatides-Woo traversal in cell units from a to b, clipped to the stored
  // region: a coarse walk over 4^3 cubes skips every cube with nothing to do (all cells
  // known, or, like the walk this replaces, the cube's first cell outside the region); in the
  // others CarveCube collects the cells the ray crosses and marks the unknown ones free. The
  // end cell is marked only when include_end (a hit's cell is left to MarkOccupied). Every
  // comparison and every floating-point operation that decides which cells are crossed is
  // the one of the straightforward walk (same operands, same order, same tie-breaking), so
  // the cells are the same bit for bit.
  double s0, s1;
  if (!ClipSegment(a, b, lo_clip_, hi_clip_, &s0, &s1)) return;
  const double kInf = std::numeric_limits<double>::infinity();
  Ray ray;
  ray.include_end = include_end;
  ray.end_inside = s1 >= 1.0;
  int E[3];  // the end cell
  for (int i = 0; i < 3; ++i) {
    ray.a[i] = a[i];
    ray.d[i] = b[i] - a[i];
    E[i] = FloorInt(b[i]);
    ray.end_cube[i] = E[i] >> 2;
  }
  ray.end_sub = ((E[2] & 3) * 4 + (E[1] & 3)) * 4 + (E[0] & 3);
  // Coarse walk (cube edge 4 cells). For d < 0: -4.0 / d == 4.0 / |d| and
  // (C * 4.0 - a) / d == ((C + 0) * 4.0 - a) / d exactly, so one expression per quantity with
  // the sign in `up` (1 when d > 0) serves both directions, with no branch on the sign.
  int C[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    const double d = ray.d[i];
    C[i] = FloorInt(ray.a[i] + s0 * d) >> 2;
    ray.up[i] = d > 0;
    ray.step[i] = ray.up[i] - (d < 0);
    const double ad = std::fabs(d);
    if (d != 0) {
      t_delta[i] = 4.0 / ad;
      t_max[i] = ((C[i] + ray.up[i]) * 4.0 - ray.a[i]) / d;
      ray.ft_delta[i] = 1.0 / ad;
    } else {
      t_delta[i] = t_max[i] = ray.ft_delta[i] = kInf;
    }
    ray.widen[i] = 1e-6 * ray.step[i];
  }
  ray.sub_step[0] = ray.step[0];
  ray.sub_step[1] = 4 * ray.step[1];
  ray.sub_step[2] = 16 * ray.step[2];
  // The walk's cube relative to cube_lo_, and its bit in done_, stepped along with it.
  const long u0[3] = {long(C[0]) - cube_lo_.x(), long(C[1]) - cube_lo_.y(), long(C[2]) - cube_lo_.z()};
  const uint64_t* const done = done_.get();
  double s_in = s0;
  Dda3 coarse(t_max, t_delta);
  // Fast path: when the walk cannot leave the cubes over the region, no step needs a range
  // check. Along axis i it crosses at most |d_i| (s1 - s0) / 4 + 1 cube faces, plus one for
  // the rounding of its crossing parameters (below 1e-13, against a spacing of 4 / |d_i| >=
  // 1e-4 between crossings).
  bool contained = done != nullptr;
  for (int i = 0; i < 3; ++i) {  // (& not &&: the sign of d is a coin toss, no branches)
    const double n = cube_n_[i], u = double(u0[i]);
    const double reach = std::fabs(ray.d[i]) * (s1 - s0) / 4.0 + 2.0;
    const int down = ray.up[i] - ray.step[i];  // 1 when d < 0
    const double lo_end = u - double(down) * reach, hi_end = u + double(ray.up[i]) * reach;
    contained = contained & (lo_end >= 0) & (hi_end < n) & (n < double(1 << 21));
  }
  if (contained) {
    // The cube as three 21-bit fields of one word (a field never borrows: it stays >= 0).
    uint64_t pc = uint64_t(u0[0]) | (uint64_t(u0[1]) << 21) | (uint64_t(u0[2]) << 42);
    const uint64_t dpc[3] = {uint64_t(int64_t(ray.step[0])), uint64_t(int64_t(ray.step[1]) * (int64_t(1) << 21)),
                             uint64_t(int64_t(ray.step[2]) * (int64_t(1) << 42))};
    const long ddi[3] = {ray.step[0], ray.step[1] * cube_nx_, ray.step[2] * cube_nxy_};
    long di = u0[2] * cube_nxy_ + u0[1] * cube_nx_ + u0[0];
    constexpr uint64_t kField = (uint64_t(1) << 21) - 1;
    long k = 0;
    while (k < 100000) {
      const double tmin = coarse.Choose();
      const double s_out = s1 < tmin ? s1 : tmin;  // std::min(tmin, s1)
      ++k;
      if (!((done[di >> 6] >> (di & 63)) & 1)) {
        const int cube[3] = {int(pc & kField) + cube_lo_.x(), int((pc >> 21) & kField) + cube_lo_.y(),
                             int(pc >> 42) + cube_lo_.z()};
        CarveCube(ray, cube, s_in, s_out, st);
      }
      if (s_out >= s1) break;
      const int axis = coarse.Axis();
      di += ddi[axis];
      pc += dpc[axis];
      coarse.Step();
      s_in = s_out;
    }
    st->cubes_visited += k;
    return;
  }
  // Checked path (rays that reach the region's edge): out of range is u >= n (unsigned).
  unsigned ux = unsigned(u0[0]), uy = unsigned(u0[1]), uz = unsigned(u0[2]);
  const unsigned nx = unsigned(cube_n_.x()), ny = unsigned(cube_n_.y()), nz = unsigned(cube_n_.z());
  const long dsx = ray.step[0], dsy = ray.step[1] * cube_nx_, dsz = ray.step[2] * cube_nxy_;
  long di = long(uz) * cube_nxy_ + long(uy) * cube_nx_ + long(ux);
  const int lox = cube_lo_.x(), loy = cube_lo_.y(), loz = cube_lo_.z();
  long coarse_steps = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    const double tmin = coarse.Choose();
    const double s_out = s1 < tmin ? s1 : tmin;  // std::min(tmin, s1)
    ++coarse_steps;
    // Something to do in this cube? Not outside the cubes over the region, nor when its done
    // bit is set (without the bits, CarveCube asks the block).
    if (ux < nx && uy < ny && uz < nz && !(done && ((done[di >> 6] >> (di & 63)) & 1))) {
      const int cube[3] = {int(ux) + lox, int(uy) + loy, int(uz) + loz};
      CarveCube(ray, cube, s_in, s_out, st);
    }
    if (s_out >= s1) break;
    const int mx = -coarse.TookX(), my = -coarse.TookY(), mz = -coarse.TookZ();
    ux += unsigned(ray.step[0] & mx);
    uy += unsigned(ray.step[1] & my);
    uz += unsigned(ray.step[2] & mz);
    di += (dsx & mx) + (dsy & my) + (dsz & mz);
    coarse.Step();
    s_in = s_out;
  }
  st->cubes_visited += coarse_steps;
}

void ObservedMap::CarveCube(const Ray& ray, const int C[3], double s_in, double s_out,
                            MapUpdateStats* st) {
  Block* blk = FindBlock(C[0] >> 2, C[1] >> 2, C[2] >> 2);
  const int cube = ((C[2] & 3) * 4 + (C[1] & 3)) * 4 + (C[0] & 3);
  if (!done_) {
    // No done bits (a huge region): the block says whether the cube is full, and cubes whose
    // first cell is outside the region are skipped here.
    if (C[0] < cube_min_.x() || C[1] < cube_min_.y() || C[2] < cube_min_.z()) return;
    if (blk && ((blk->full >> cube) & 1)) return;
  }
  // Fine walk inside this cube over [s_in, s_out]. Its first cell, as the walk computes it:
  int l[3];  // cell inside the cube, 0..3 per axis
  for (int i = 0; i < 3; ++i) {
    const int c0 = C[i] * 4;
    l[i] = ClampInt(FloorInt(ray.a[i] + s_in * ray.d[i]), c0, c0 + 3) - c0;
  }
  const bool end_here = ray.end_inside & (((ray.end_cube[0] ^ C[0]) | (ray.end_cube[1] ^ C[1]) |
                                            (ray.end_cube[2] ^ C[2])) == 0);
  const uint64_t known = blk ? blk->known[cube] : 0;
  // The end cell's bit when the ray ends here and it is not to be marked.
  const uint64_t end_bit = uint64_t(end_here & !ray.include_end) << ray.end_sub;
  if (blk) {
    // Nothing new here for sure? The walk moves from its first cell monotonically along each
    // axis and takes no crossing at or past s_out, so its cells lie in the box from the first
    // cell to the cell of the point at s_out, widened by 1e-6 cells along the ray (the walk's
    // rounding is below 1e-12 cells). When every cell of that box is known (the end cell
    // aside when it is not to be marked), the walk would mark nothing: skip it.
    uint64_t box = ~uint64_t(0);
    for (int i = 0; i < 3; ++i) {
      const int far = FloorInt(ray.a[i] + s_out * ray.d[i] + ray.widen[i]) - C[i] * 4;
      const int lo = ClampInt(far < l[i] ? far : l[i], 0, 3);
      const int hi = ClampInt(far > l[i] ? far : l[i], 0, 3);
      box &= kRangeBits[i][lo][hi];
    }
    if ((box & ~known & ~end_bit) == 0) {
      ++st->walks_skipped;
      return;
    }
  }
  const double kInf = std::numeric_limits<double>::infinity();
  double ft[3];
  for (int i = 0; i < 3; ++i) {
    const int c = C[i] * 4 + l[i];
    ft[i] = ray.d[i] != 0 ? (c + ray.up[i] - ray.a[i]) / ray.d[i] : kInf;
  }
  // The end cell's bit, when the ray ends in this cube; else a bit no cell has.
  const int stop_sub = end_here ? ray.end_sub : 64;
  int sub = (l[2] * 4 + l[1]) * 4 + l[0];
  uint64_t mask = 0;
  long fine_steps = 0;
  Dda3 fine(ft, ray.ft_delta);
  for (int k = 0; k < 16; ++k) {
    mask |= uint64_t(1) << sub;
    ++fine_steps;
    if (sub == stop_sub) break;
    if (fine.Choose() >= s_out) break;
    const int fa = fine.Axis();
    l[fa] += ray.step[fa];
    if (unsigned(l[fa]) > 3u) break;
    sub += ray.sub_step[fa];
    fine.Step();
  }
  st->cells_visited += fine_steps;
  mask &= ~end_bit;
  const uint64_t fresh = mask & ~known;
  if (fresh) {
    if (!blk) blk = CreateBlock(C[0] >> 2, C[1] >> 2, C[2] >> 2);
    MarkFree(blk, cube, fresh, st);
  }
}

void ObservedMap::MarkFree(Block* b, int cube, uint64_t fresh, MapUpdateStats* st) {
  b = Writable(b);
  b->known[cube] |= fresh;
  if (b->known[cube] == ~uint64_t(0)) {
    b->full |= uint64_t(1) << cube;
    SetCubeDone(b->bx * 4 + cube % 4, b->by * 4 + (cube / 4) % 4, b->bz * 4 + cube / 16);
  }
  const int n = PopCount(fresh);
  free_count_ += n;
  st->new_free += n;
  if (eager_tree_) {
    for (uint64_t m = fresh; m; m &= m - 1) {
      const int sub = __builtin_ctzll(m);
      const int x = b->bx * kB + (cube % 4) * 4 + sub % 4;
      const int y = b->by * kB + ((cube / 4) % 4) * 4 + (sub / 4) % 4;
      const int z = b->bz * kB + (cube / 16) * 4 + sub / 16;
      tree_->updateNode(octomap::point3d(float((x + 0.5) * res_), float((y + 0.5) * res_),
                                         float((z + 0.5) * res_)),
                        false, true);
    }
  }
  tree_dirty_ = true;
}

MapUpdateStats ObservedMap::Insert(const Scan& scan) {
  MapUpdateStats st;
  const Eigen::Vector3d o = scan.origin_W / res_;  // in cell units
  for (const Return& r : scan.returns) {
    ++st.rays;
    const Eigen::Vector3d e = r.end_W.cast<double>() / res_;
    const double len = (e - o).norm() * res_;
    if (len > carve_range_) {
      // Free space only up to carve_range; the hit is recorded wherever it is.
      CarveRay(o, o + (e - o) * (carve_range_ / len), true, &st);
    } else {
      CarveRay(o, e, !r.hit, &st);
    }
    if (r.hit) MarkOccupied(int(std::floor(e.x())), int(std::floor(e.y())), int(std::floor(e.z())), &st);
  }
  if (st.new_occupied > 0) ForgetNear();
  return st;
}

template <class Visit>
void ObservedMap::ForEachOccupiedNear(const Eigen::Vector3d& p, double radius,
                                      const Visit& visit) const {
  if (cloud_->pts.empty() || !(radius >= 0.0) || !p.allFinite()) return;
  const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    // One cell of slack each side: the caller's float test decides. Clamped to the region in
    // double first, so a huge radius or a far point cannot overflow the int.
    const double l = std::floor((p[a] - radius) / res_) - 1.0, h = std::floor((p[a] + radius) / res_) + 1.0;
    if (l > hi_cell_[a] || h < lo_cell_[a]) return;
    lo[a] = std::max(lo_cell_[a], int(std::max(l, double(lo_cell_[a]))));
    hi[a] = std::min(hi_cell_[a], int(std::min(h, double(hi_cell_[a]))));
  }
  // The centres' coordinates per axis over the box, as MarkOccupied rounds them. (Read from
  // a table: GCC 12 at -O3 drops the float rounding of float((x + 0.5) r) when it converts a
  // pair of them together and the result is widened again; the table keeps the floats.)
  std::array<std::vector<float>, 3> axis;  // local: queries on one map may run concurrently
  for (int a = 0; a < 3; ++a) {
    axis[a].resize(size_t(hi[a] - lo[a] + 1));
    for (int i = lo[a]; i <= hi[a]; ++i) axis[a][size_t(i - lo[a])] = float((i + 0.5) * res_);
  }
  // Cubes whose centres all lie farther than this from p are skipped (the float test cannot
  // take them: its error is ~1e-7 relative; the slack is 1e-4 m).
  const double reach = radius + 1e-4;
  const double reach2 = reach * reach;
  auto gap = [&](int a, int c0) {  // p's distance along axis a to cube cells c0..c0+3's centres
    const double lo_c = (c0 + 0.5) * res_, hi_c = (c0 + 3.5) * res_;
    return p[a] < lo_c ? lo_c - p[a] : (p[a] > hi_c ? p[a] - hi_c : 0.0);
  };
  for (int bz = lo[2] >> 4; bz <= hi[2] >> 4; ++bz) {
    for (int by = lo[1] >> 4; by <= hi[1] >> 4; ++by) {
      for (int bx = lo[0] >> 4; bx <= hi[0] >> 4; ++bx) {
        const Block* b = FindBlock(bx, by, bz);
        if (!b) continue;
        // The block's cubes that overlap the box, in index order (z, y, x): the visiting
        // order is the blocks', whatever the box.
        const int b0[3] = {bx * kB, by * kB, bz * kB};
        int c_lo[3], c_hi[3];
        for (int a = 0; a < 3; ++a) {
          c_lo[a] = std::max(0, (lo[a] - b0[a]) >> 2);
          c_hi[a] = std::min(3, (hi[a] - b0[a]) >> 2);
        }
        for (int cz = c_lo[2]; cz <= c_hi[2]; ++cz) {
          const int z0 = b0[2] + cz * 4;
          const double gz = gap(2, z0);
          for (int cy = c_lo[1]; cy <= c_hi[1]; ++cy) {
            const int y0 = b0[1] + cy * 4;
            const double gyz = gap(1, y0) * gap(1, y0) + gz * gz;
            if (gyz > reach2) continue;
            for (int cx = c_lo[0]; cx <= c_hi[0]; ++cx) {
              const int c = (cz * 4 + cy) * 4 + cx;
              uint64_t m = b->occ[c];
              if (!m) continue;
              const int x0 = b0[0] + cx * 4;
              const double gx = gap(0, x0);
              if (gx * gx + gyz > reach2) continue;
              while (m) {
                const int bit = __builtin_ctzll(m);
                m &= m - 1;
                const int x = x0 + (bit & 3), y = y0 + ((bit >> 2) & 3), z = z0 + (bit >> 4);
                if (x < lo[0] || x > hi[0] || y < lo[1] || y > hi[1] || z < lo[2] || z > hi[2]) continue;
                const float fx = axis[0][size_t(x - lo[0])], fy = axis[1][size_t(y - lo[1])],
                            fz = axis[2][size_t(z - lo[2])];
                visit(SquaredDistance(q, fx, fy, fz), fx, fy, fz);
              }
            }
          }
        }
      }
    }
  }
}

void ObservedMap::OccupiedWithin(const Eigen::Vector3d& p, double radius,
                                 std::vector<Eigen::Vector3d>* out) const {
  // Strictly below float(radius^2), nanoflann's radius test: the set its radius search over
  // the centres returned (the reference test checks it against one); in the blocks' order.
  const float r2 = float(radius * radius);
  // A small query inside the cached ball filters the ball's centres (kept in the blocks'
  // order, so the order is the walk's too); else the ball is taken again around p, a margin
  // wider. Any centre the float test takes is within radius + 1e-6 of p, so inside the ball
  // by the slack. A large query (a stop plan's) walks the blocks and leaves the ball alone.
  constexpr double kCachedMax = 2.5, kMargin = 0.3, kSlack = 1e-3;  // m
  if (near_ && radius >= 0.0 && radius <= kCachedMax && p.allFinite()) {
    NearCache& c = *near_;
    std::lock_guard<std::mutex> lock(c.mutex);
    if (!(c.valid && (p - c.centre).norm() + radius + kSlack <= c.radius)) {
      c.xyz.clear();
      c.centre = p;
      c.radius = radius + kMargin;
      const float R2 = float(c.radius * c.radius);
      ForEachOccupiedNear(p, c.radius, [&](float d2, float x, float y, float z) {
        if (d2 < R2) c.xyz.insert(c.xyz.end(), {x, y, z});
      });
      c.valid = true;
    }
    const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
    for (size_t i = 0; i + 2 < c.xyz.size(); i += 3) {
      const float fx = c.xyz[i], fy = c.xyz[i + 1], fz = c.xyz[i + 2];
      if (SquaredDistance(q, fx, fy, fz) < r2) out->emplace_back(double(fx), double(fy), double(fz));
    }
    return;
  }
  ForEachOccupiedNear(p, radius, [&](float d2, float x, float y, float z) {
    if (d2 < r2) out->emplace_back(double(x), double(y), double(z));
  });
}

double ObservedMap::Clearance(const Eigen::Vector3d& p, double max_distance) const {
  // The nearest centre's float distance, as nanoflann's nearest-neighbour search gave it.
  // Boxes of growing reach: once the nearest found is inside the reach (by a millimetre, far
  // beyond the float test's error), nothing outside it can be nearer; any centre beyond
  // max_distance's box is farther than max_distance.
  if (cloud_->pts.empty() || !(max_distance >= 0.0)) return max_distance;
  // A reach past every stored cell's centre is final whatever max_distance asks.
  const Eigen::Vector3d lo_W = (lo_cell_.cast<double>() + Eigen::Vector3d::Constant(0.5)) * res_;
  const Eigen::Vector3d hi_W = (hi_cell_.cast<double>() + Eigen::Vector3d::Constant(0.5)) * res_;
  const double all = (p - lo_W).cwiseAbs().cwiseMax((p - hi_W).cwiseAbs()).norm() + res_;
  double reach = std::min(max_distance, 4 * res_);
  for (;;) {
    float best = std::numeric_limits<float>::infinity();
    ForEachOccupiedNear(p, reach, [&](float d2, float, float, float) { best = std::min(best, d2); });
    const bool found = std::isfinite(best) && double(std::sqrt(best)) <= reach - 1e-3;
    if (found || reach >= max_distance || reach >= all) {
      return std::isfinite(best) ? std::min(max_distance, double(std::sqrt(best))) : max_distance;
    }
    reach = std::min(max_distance, 2.0 * reach);
  }
}

safety::Occupancy ObservedMap::OccupancyAt(const Eigen::Vector3d& p) const {
  const uint8_t s = CellStateConst(int(std::floor(p.x() / res_)), int(std::floor(p.y() / res_)),
                                   int(std::floor(p.z() / res_)));
  return s == 2 ? safety::Occupancy::kOccupied
                : (s == 1 ? safety::Occupancy::kFree : safety::Occupancy::kUnknown);
}

const octomap::OcTree& ObservedMap::Tree() const {
  if (!tree_dirty_) return *tree_;
  if (!eager_tree_) {
    // Lazy mode: bring the tree up to date from the cell cache, every known cell once.
    tree_->clear();
    for (const auto& blk : blocks_) {
      const int bx = blk->bx, by = blk->by, bz = blk->bz;
      const Block& b = *blk;
      for (int i = 0; i < kB * kB * kB; ++i) {
        if (!((b.known[i >> 6] >> (i & 63)) & 1)) continue;
        const bool occ = (b.occ[i >> 6] >> (i & 63)) & 1;
        const int cube = i >> 6, sub = i & 63;
        const int x = bx * kB + (cube % 4) * 4 + sub % 4;
        const int y = by * kB + ((cube / 4) % 4) * 4 + (sub / 4) % 4;
        const int z = bz * kB + (cube / 16) * 4 + sub / 16;
        tree_->updateNode(octomap::point3d(float((x + 0.5) * res_), float((y + 0.5) * res_),
                                           float((z + 0.5) * res_)),
                          occ, true);
      }
    }
  }
  tree_->updateInnerOccupancy();
  tree_->prune();
  tree_dirty_ = false;
  return *tree_;
}

bool ObservedMap::WriteTree(const std::string& path) const {
  std::ostringstream bt;
  if (!Tree().writeBinaryConst(bt)) return false;
  WriteFileAtomic(path, bt.str());
  return true;
}

}  // namespace skystop
