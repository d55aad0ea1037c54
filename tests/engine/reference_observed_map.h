#pragma once
// TEST-ONLY REFERENCE: a verbatim copy of engine/observed_map.h as of commit 015982d (before
// the map-update speed work of issue 12), with ObservedMap renamed ReferenceObservedMap and
// put in namespace skystop::reference. Compiled only into the test binary; the reference
// test checks that today's ObservedMap builds the same map bit for bit. Do not "improve" it;
// its comment below is the old one, kept with the code it describes.
// The observed map: what the sensor has seen, and nothing else. It implements the safety
// module's MapQuery.
//
// Design (measured in tests/bench): an OctoMap OcTree is the map of record (occupied /
// free / unknown, exportable as .bt), but octomap's insertPointCloud redoes every cell of
// every ray and updates inner nodes each time (about 300 ms per 2,000-point scan here). So:
//  * a flat cache of cell states in 16^3 blocks, hashed, is the hot path: each ray walks its
//    cells with a 3-D DDA and stops costing anything for cells already known (the world is
//    static, so a known-free cell is never carved again, and an occupied cell stays occupied);
//  * the OcTree is filled from the cache when someone asks for it (Tree(), WriteTree()), or,
//    with `eager_tree`, every changed cell goes to it as the scan is integrated (lazy inner
//    nodes). Both give the same tree; eager mode costs about a microsecond per new cell
//    (docs/performance.md), which a 100x-real-time trial cannot afford;
//  * occupied cell centres go into a nanoflann KD-tree with incremental inserts, which
//    answers the nearest-point and radius queries.
// Cells are aligned like octomap's keys: cell i spans [i r, (i + 1) r).

#include "engine/observed_map.h"  // MapUpdateStats
#include "engine/sensor.h"
#include "safety/map_query.h"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

namespace octomap {
class OcTree;
}

namespace skystop {
namespace reference {

using skystop::MapUpdateStats;  // the engine's counters (engine/observed_map.h)

/// The observed occupancy map built from scans.
class ReferenceObservedMap final : public safety::MapQuery {
 public:
  /// Cells outside [lo, hi] (plus one metre) are never stored: they read as unknown.
  /// `carve_range`: free space is carved along each ray up to this distance (hits are
  /// recorded to the sensor's full range).
  ReferenceObservedMap(double resolution, const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W,
              bool eager_tree = false, double carve_range = 1e9);
  ~ReferenceObservedMap() override;

  /// Integrates one scan: free space along each ray, occupied at each hit.
  MapUpdateStats Insert(const Scan& scan);

  // safety::MapQuery
  void OccupiedWithin(const Eigen::Vector3d& p_W, double radius,
                      std::vector<Eigen::Vector3d>* out) const override;
  double Clearance(const Eigen::Vector3d& p_W, double max_distance) const override;
  safety::Occupancy OccupancyAt(const Eigen::Vector3d& p_W) const override;
  double Resolution() const override { return res_; }

  /// All occupied cell centres, in insertion order (for drawing).
  const std::vector<Eigen::Vector3f>& OccupiedCentres() const { return occupied_; }
  size_t FreeCells() const { return free_count_; }
  /// The OcTree of record, with inner nodes brought up to date.
  const octomap::OcTree& Tree() const;
  /// Writes the OcTree as an OctoMap .bt file (octovis reads it); false on failure.
  bool WriteTree(const std::string& path) const;

  // (The one addition to the verbatim copy: this read-only accessor, for the test.)
  /// Read-only access for tests and tools: calls f(cx, cy, cz, known, occupied) once for
  /// every cube of 4^3 cells that holds a known cell, in no particular order. Cube (cx, cy,
  /// cz) spans cells [4 cx, 4 cx + 4) x [4 cy, ..) x [4 cz, ..); cell (x, y, z) is bit
  /// ((z & 3) * 4 + (y & 3)) * 4 + (x & 3) of both words.
  template <class F>
  void ForEachKnownCube(F&& f) const;

 private:
  struct Cloud;  // nanoflann dataset adaptor over occupied_
  struct Index;
  /// 16^3 cells as two bitsets (1 KB, so that the hot working set stays in cache):
  /// known (observed at all) and occupied. Unknown = !known.
  struct Block {
    uint64_t known[64] = {};
    uint64_t occ[64] = {};
  };

  bool InRegion(int x, int y, int z) const;
  Block* BlockAt(int x, int y, int z, bool create);
  uint8_t CellStateConst(int x, int y, int z) const;  ///< 0 unknown, 1 free, 2 occupied
  void MarkFreeCell(int x, int y, int z, Block* b, int i, MapUpdateStats* st);
  void CarveRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool include_end,
                MapUpdateStats* st);
  void MarkOccupied(int x, int y, int z, MapUpdateStats* st);

  double res_;
  bool eager_tree_;
  double carve_range_;
  Eigen::Vector3i lo_cell_, hi_cell_;
  std::unordered_map<uint64_t, std::unique_ptr<Block>> blocks_;
  uint64_t cached_key_ = ~0ull;
  Block* cached_block_ = nullptr;
  std::vector<Eigen::Vector3f> occupied_;
  size_t indexed_ = 0;
  size_t free_count_ = 0;
  std::unique_ptr<Cloud> cloud_;
  std::unique_ptr<Index> index_;
  std::unique_ptr<octomap::OcTree> tree_;
  mutable bool tree_dirty_ = false;
};

template <class F>
void ReferenceObservedMap::ForEachKnownCube(F&& f) const {
  for (const auto& kv : blocks_) {
    const uint64_t k = kv.first;
    const int bx = int((k >> 42) & 0x1FFFFF) - (1 << 20);
    const int by = int((k >> 21) & 0x1FFFFF) - (1 << 20);
    const int bz = int(k & 0x1FFFFF) - (1 << 20);
    for (int cube = 0; cube < 64; ++cube) {
      if (kv.second->known[cube] == 0) continue;
      f(bx * 4 + cube % 4, by * 4 + (cube / 4) % 4, bz * 4 + cube / 16, kv.second->known[cube],
        kv.second->occ[cube]);
    }
  }
}

}  // namespace reference
}  // namespace skystop
