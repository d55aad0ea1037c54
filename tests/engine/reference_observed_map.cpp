// TEST-ONLY REFERENCE: verbatim copy of engine/observed_map.cpp as of commit 015982d, renamed
// (see reference_observed_map.h).
#include "reference_observed_map.h"

#include "engine/nanoflann_include.h"
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>

namespace skystop {
namespace reference {

struct ReferenceObservedMap::Cloud {
  const std::vector<Eigen::Vector3f>* pts;
  size_t kdtree_get_point_count() const { return pts->size(); }
  float kdtree_get_pt(size_t i, size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const { return false; }
};

struct ReferenceObservedMap::Index {
  using Tree = nanoflann::KDTreeSingleIndexDynamicAdaptor<
      nanoflann::L2_Simple_Adaptor<float, Cloud>, Cloud, 3, size_t>;
  explicit Index(const Cloud& c)
      : tree(3, c, nanoflann::KDTreeSingleIndexAdaptorParams(16), size_t(1) << 24) {}
  Tree tree;
};

namespace {
constexpr int kB = 16;  // block edge in cells
inline uint64_t BlockKey(int bx, int by, int bz) {
  return (uint64_t(uint32_t(bx + (1 << 20))) << 42) | (uint64_t(uint32_t(by + (1 << 20))) << 21) |
         uint64_t(uint32_t(bz + (1 << 20)));
}
}  // namespace

ReferenceObservedMap::ReferenceObservedMap(double res, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         bool eager_tree, double carve_range)
    : res_(res), eager_tree_(eager_tree), carve_range_(carve_range) {
  for (int i = 0; i < 3; ++i) {
    lo_cell_[i] = static_cast<int>(std::floor((lo[i] - 1.0) / res));
    hi_cell_[i] = static_cast<int>(std::floor((hi[i] + 1.0) / res));
  }
  cloud_ = std::make_unique<Cloud>();
  cloud_->pts = &occupied_;
  index_ = std::make_unique<Index>(*cloud_);
  tree_ = std::make_unique<octomap::OcTree>(res);
}

ReferenceObservedMap::~ReferenceObservedMap() = default;

bool ReferenceObservedMap::InRegion(int x, int y, int z) const {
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

ReferenceObservedMap::Block* ReferenceObservedMap::BlockAt(int x, int y, int z, bool create) {
  if (!InRegion(x, y, z)) return nullptr;
  const uint64_t key = BlockKey(x >> 4, y >> 4, z >> 4);  // arithmetic shift: floor(x / 16)
  if (key != cached_key_) {
    auto it = blocks_.find(key);
    if (it == blocks_.end()) {
      if (!create) return nullptr;
      it = blocks_.emplace(key, std::make_unique<Block>()).first;
    }
    cached_key_ = key;
    cached_block_ = it->second.get();
  }
  return cached_block_;
}

uint8_t ReferenceObservedMap::CellStateConst(int x, int y, int z) const {
  if (!InRegion(x, y, z)) return 0;
  auto it = blocks_.find(BlockKey(x >> 4, y >> 4, z >> 4));
  if (it == blocks_.end()) return 0;
  const int i = CellIndex(x, y, z);
  const Block& b = *it->second;
  if (!((b.known[i >> 6] >> (i & 63)) & 1)) return 0;
  return ((b.occ[i >> 6] >> (i & 63)) & 1) ? 2 : 1;
}

void ReferenceObservedMap::MarkOccupied(int x, int y, int z, MapUpdateStats* st) {
  Block* b = BlockAt(x, y, z, true);
  if (!b) return;
  const int i = CellIndex(x, y, z);
  const uint64_t bit = uint64_t(1) << (i & 63);
  if (b->occ[i >> 6] & bit) return;  // occupied stays occupied: the world is static
  if (b->known[i >> 6] & bit) --free_count_;
  b->known[i >> 6] |= bit;
  b->occ[i >> 6] |= bit;
  ++st->new_occupied;
  const Eigen::Vector3f centre(float((x + 0.5) * res_), float((y + 0.5) * res_),
                               float((z + 0.5) * res_));
  occupied_.push_back(centre);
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
    double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    *s0 = std::max(*s0, ta);
    *s1 = std::min(*s1, tb);
  }
  return *s0 <= *s1;
}

}  // namespace

void ReferenceObservedMap::CarveRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool include_end,
                           MapUpdateStats* st) {
  // Two-level Amanatides-Woo traversal in cell units from a to b, clipped to the stored
  // region: a coarse walk over 4^3 cubes skips every cube whose cells are all known; inside
  // the others a fine walk marks the unknown cells free. The end cell is marked only when
  // include_end (a hit's cell is left to MarkOccupied).
  const Eigen::Vector3d lo = lo_cell_.cast<double>();
  const Eigen::Vector3d hi = (hi_cell_.array() + 1).cast<double>() - 1e-9;
  double s0, s1;
  if (!ClipSegment(a, b, lo, hi, &s0, &s1)) return;
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector3i end_cell(int(std::floor(b.x())), int(std::floor(b.y())), int(std::floor(b.z())));
  const bool end_inside = s1 >= 1.0;
  const double kInf = std::numeric_limits<double>::infinity();
  // Coarse walk (cube edge 4 cells).
  const Eigen::Vector3d p0 = a + s0 * d;
  Eigen::Vector3i C;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    C[i] = int(std::floor(p0[i])) >> 2;
    if (d[i] > 0) {
      step[i] = 1;
      t_delta[i] = 4.0 / d[i];
      t_max[i] = ((C[i] + 1) * 4.0 - a[i]) / d[i];
    } else if (d[i] < 0) {
      step[i] = -1;
      t_delta[i] = -4.0 / d[i];
      t_max[i] = (C[i] * 4.0 - a[i]) / d[i];
    } else {
      step[i] = 0;
      t_delta[i] = t_max[i] = kInf;
    }
  }
  double s_in = s0;
  for (int guard = 0; guard < 100000; ++guard) {
    int axis = t_max[0] < t_max[1] ? 0 : 1;
    if (t_max[2] < t_max[axis]) axis = 2;
    const double s_out = std::min(t_max[axis], s1);
    Block* blk = BlockAt(C.x() * 4, C.y() * 4, C.z() * 4, true);
    const int cube = CubeIndex(C.x() * 4, C.y() * 4, C.z() * 4);
    ++st->cubes_visited;
    if (blk && blk->known[cube] != ~uint64_t(0)) {
      // Fine walk inside this cube over [s_in, s_out].
      const Eigen::Vector3d pm = a + s_in * d;
      Eigen::Vector3i c;
      int fstep[3];
      double ft_max[3], ft_delta[3];
      for (int i = 0; i < 3; ++i) {
        c[i] = std::clamp(int(std::floor(pm[i])), C[i] * 4, C[i] * 4 + 3);
        if (d[i] > 0) {
          fstep[i] = 1;
          ft_delta[i] = 1.0 / d[i];
          ft_max[i] = (c[i] + 1 - a[i]) / d[i];
        } else if (d[i] < 0) {
          fstep[i] = -1;
          ft_delta[i] = -1.0 / d[i];
          ft_max[i] = (c[i] - a[i]) / d[i];
        } else {
          fstep[i] = 0;
          ft_delta[i] = ft_max[i] = kInf;
        }
      }
      for (int k = 0; k < 16; ++k) {
        const bool is_end = end_inside && c == end_cell;
        if (!is_end || include_end) {
          const int sub = ((c.z() & 3) * 4 + (c.y() & 3)) * 4 + (c.x() & 3);
          if (!((blk->known[cube] >> sub) & 1)) MarkFreeCell(c.x(), c.y(), c.z(), blk, cube * 64 + sub, st);
        }
        ++st->cells_visited;
        if (is_end) break;
        int fa = ft_max[0] < ft_max[1] ? 0 : 1;
        if (ft_max[2] < ft_max[fa]) fa = 2;
        if (ft_max[fa] >= s_out) break;
        c[fa] += fstep[fa];
        if (c[fa] < C[fa] * 4 || c[fa] > C[fa] * 4 + 3) break;
        ft_max[fa] += ft_delta[fa];
      }
    }
    if (s_out >= s1) break;
    C[axis] += step[axis];
    t_max[axis] += t_delta[axis];
    s_in = s_out;
  }
}

void ReferenceObservedMap::MarkFreeCell(int x, int y, int z, Block* b, int i, MapUpdateStats* st) {
  b->known[i >> 6] |= uint64_t(1) << (i & 63);
  ++free_count_;
  ++st->new_free;
  if (eager_tree_)
    tree_->updateNode(octomap::point3d(float((x + 0.5) * res_), float((y + 0.5) * res_),
                                       float((z + 0.5) * res_)),
                      false, true);
  tree_dirty_ = true;
}

MapUpdateStats ReferenceObservedMap::Insert(const Scan& scan) {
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
  if (occupied_.size() > indexed_) {
    index_->tree.addPoints(indexed_, occupied_.size() - 1);
    indexed_ = occupied_.size();
  }
  return st;
}

void ReferenceObservedMap::OccupiedWithin(const Eigen::Vector3d& p, double radius,
                                 std::vector<Eigen::Vector3d>* out) const {
  if (indexed_ == 0) return;
  const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
  std::vector<std::pair<size_t, float>> hits;
  nanoflann::RadiusResultSet<float, size_t> rs(float(radius * radius), hits);
  index_->tree.findNeighbors(rs, q, nanoflann::SearchParams(32, 0, false));
  out->reserve(out->size() + hits.size());
  for (const auto& h : hits) out->push_back(occupied_[h.first].cast<double>());
}

double ReferenceObservedMap::Clearance(const Eigen::Vector3d& p, double max_distance) const {
  if (indexed_ == 0) return max_distance;
  const float q[3] = {float(p.x()), float(p.y()), float(p.z())};
  size_t idx = 0;
  float d2 = 0;
  nanoflann::KNNResultSet<float, size_t> rs(1);
  rs.init(&idx, &d2);
  index_->tree.findNeighbors(rs, q, nanoflann::SearchParams());
  if (rs.size() == 0) return max_distance;
  return std::min(max_distance, double(std::sqrt(d2)));
}

safety::Occupancy ReferenceObservedMap::OccupancyAt(const Eigen::Vector3d& p) const {
  const uint8_t s = CellStateConst(int(std::floor(p.x() / res_)), int(std::floor(p.y() / res_)),
                                   int(std::floor(p.z() / res_)));
  return s == 2 ? safety::Occupancy::kOccupied
                : (s == 1 ? safety::Occupancy::kFree : safety::Occupancy::kUnknown);
}

const octomap::OcTree& ReferenceObservedMap::Tree() const {
  if (!tree_dirty_) return *tree_;
  if (!eager_tree_) {
    // Lazy mode: bring the tree up to date from the cell cache, every known cell once.
    tree_->clear();
    for (const auto& kv : blocks_) {
      const uint64_t k = kv.first;
      const int bx = int((k >> 42) & 0x1FFFFF) - (1 << 20);
      const int by = int((k >> 21) & 0x1FFFFF) - (1 << 20);
      const int bz = int(k & 0x1FFFFF) - (1 << 20);
      const Block& b = *kv.second;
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

bool ReferenceObservedMap::WriteTree(const std::string& path) const {
  return Tree().writeBinaryConst(path);
}

}  // namespace reference
}  // namespace skystop
