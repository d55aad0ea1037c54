#pragma once
// The observed map: what the sensor has seen, and nothing else. It implements the safety
// module's MapQuery (occupied points within a radius, clearance, occupied / free / unknown).
//
// Cells of edge `resolution`, aligned like OctoMap's keys (cell i spans [i r, (i + 1) r)),
// are held in 16^3-cell blocks as two bitsets, known and occupied. A scan carves free space
// along each ray up to `carve_range` and marks each hit occupied; a ray walks the 4^3-cell
// cubes it crosses and skips those whose cells on its path are all known. The world is
// static: a known cell never changes again.
// Rules kept: the map is bit for bit the one the plain cell-by-cell walk builds, and every
// query answers exactly as a KD-tree over the occupied centres would (distances summed in
// float, in the same order); tests/engine/map_reference_test.cpp holds both. No index is
// kept: queries read the blocks' bits over their box (the monitor's small ball is filtered
// from the last walk until the occupied cells change). The OcTree of record (Tree(),
// WriteTree()) is filled from the cells on demand, or at every scan with `eager_tree`.
// Copies share blocks, copy on write; queries may run from several threads at once.
// Why it is built so, with figures: docs/design.md ("The observed map"), docs/performance.md.

#include "engine/sensor.h"
#include "safety/map_query.h"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace octomap {
class OcTree;
}

namespace skystop {

/// Counters of one map update, for benchmarks and the trial log.
struct MapUpdateStats {
  int rays = 0;
  long cells_visited = 0;
  long cubes_visited = 0;
  int new_free = 0;
  int new_occupied = 0;
  long walks_skipped = 0;  ///< fine walks found needless by the box test (not walked)
};

/// The observed occupancy map built from scans.
class ObservedMap final : public safety::MapQuery {
 public:
  /// Cells outside [lo, hi] (plus one metre) are never stored: they read as unknown.
  /// `carve_range`: free space is carved along each ray up to this distance (hits are
  /// recorded to the sensor's full range).
  ObservedMap(double resolution, const Eigen::Vector3d& lo_W, const Eigen::Vector3d& hi_W,
              bool eager_tree = false, double carve_range = 1e9);
  ~ObservedMap() override;
  /// A copy (a trial's saved state holds one): it shares the cell blocks until either side
  /// writes, and answers every query as the original does, in the same order.
  ObservedMap(const ObservedMap& other);
  ObservedMap& operator=(const ObservedMap& other);
  ObservedMap(ObservedMap&& other) noexcept;
  ObservedMap& operator=(ObservedMap&& other) noexcept;

  /// Integrates one scan: free space along each ray, occupied at each hit.
  MapUpdateStats Insert(const Scan& scan);

  // safety::MapQuery
  void OccupiedWithin(const Eigen::Vector3d& p_W, double radius,
                      std::vector<Eigen::Vector3d>* out) const override;
  double Clearance(const Eigen::Vector3d& p_W, double max_distance) const override;
  safety::Occupancy OccupancyAt(const Eigen::Vector3d& p_W) const override;
  double Resolution() const override { return res_; }

  /// All occupied cell centres, in insertion order (for drawing).
  const std::vector<Eigen::Vector3f>& OccupiedCentres() const;
  size_t FreeCells() const { return free_count_; }
  /// The OcTree of record, with inner nodes brought up to date.
  const octomap::OcTree& Tree() const;
  /// Writes the OcTree as an OctoMap .bt file (octovis reads it), whole or not at all
  /// (WriteFileAtomic: WriteError when the disk refuses); false when OctoMap cannot encode it.
  bool WriteTree(const std::string& path) const;

  /// Read-only access for tests and tools: calls f(cx, cy, cz, known, occupied) once for
  /// every cube of 4^3 cells that holds a known cell, in no particular order. Cube (cx, cy,
  /// cz) spans cells [4 cx, 4 cx + 4) x [4 cy, ..) x [4 cz, ..); cell (x, y, z) is bit
  /// ((z & 3) * 4 + (y & 3)) * 4 + (x & 3) of both words.
  template <class F>
  void ForEachKnownCube(F&& f) const;

 private:
  struct Cloud;  // the occupied cell centres, in insertion order
  /// The occupied centres within a ball, in the blocks' order, for the small radius queries
  /// that follow the vehicle (the monitor's, every step): a query inside the ball filters it
  /// instead of walking the blocks. Emptied whenever the occupied cells change.
  struct NearCache;
  mutable std::unique_ptr<NearCache> near_;
  void ForgetNear();
  /// Calls visit(d2, x, y, z) for every occupied centre in the box p +- radius (a cell of
  /// slack), d2 its squared distance from p summed in float.
  template <class Visit>
  void ForEachOccupiedNear(const Eigen::Vector3d& p, double radius, const Visit& visit) const;
  /// 16^3 cells as two bitsets (1 KB, so that the hot working set stays in cache):
  /// known (observed at all) and occupied. Unknown = !known. `full`: bit c is set when all
  /// 64 cells of cube c are known (known[c] == ~0).
  struct Block {
    uint64_t known[64] = {};
    uint64_t occ[64] = {};
    uint64_t full = 0;
    int bx = 0, by = 0, bz = 0;  ///< block coordinates (cell >> 4)
    int slot = 0;                ///< its index in blocks_
  };

  bool InRegion(int x, int y, int z) const;
  /// The block holding cell block (bx, by, bz) (which must be in the region), or nullptr.
  Block* FindBlock(int bx, int by, int bz) const;
  Block* CreateBlock(int bx, int by, int bz);
  /// b, or its private clone when a copy of this map shares it (copy on write).
  Block* Writable(Block* b);
  void SetBlockPointer(Block* b);  ///< points the grid (or hash) at b
  uint8_t CellStateConst(int x, int y, int z) const;  ///< 0 unknown, 1 free, 2 occupied
  /// Marks the cells `fresh` (unknown ones) of cube `cube` of block b free.
  void MarkFree(Block* b, int cube, uint64_t fresh, MapUpdateStats* st);
  struct Ray;
  void CarveRay(const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool include_end,
                MapUpdateStats* st);
  /// The fine walk of one ray through cube C (cube coordinates) over [s_in, s_out].
  void CarveCube(const Ray& ray, const int C[3], double s_in, double s_out, MapUpdateStats* st);
  void MarkOccupied(int x, int y, int z, MapUpdateStats* st);

  double res_;
  bool eager_tree_;
  double carve_range_;
  Eigen::Vector3i lo_cell_, hi_cell_;
  Eigen::Vector3d lo_clip_, hi_clip_;  ///< the region in cell units, as rays are clipped to it
  Eigen::Vector3i cube_min_;  ///< the first cube whose first cell is in the region
  /// Blocks in creation order (they own the cells); looked up through a dense grid of
  /// pointers over the region's blocks, or, for a region too large for one, a hash map.
  /// Copies of the map share the blocks, and whichever writes to a shared one clones it
  /// first (a saved trial state costs a pointer per block, not the cells).
  std::vector<std::shared_ptr<Block>> blocks_;
  struct FreeDeleter {
    void operator()(void* p) const;
  };
  std::unique_ptr<Block*[], FreeDeleter> grid_;
  Eigen::Vector3i block_lo_;
  long grid_nx_ = 0, grid_nxy_ = 0;
  std::unordered_map<uint64_t, Block*> block_hash_;
  /// One bit per cube over the cubes that overlap the region (floor(lo / 4) .. hi / 4): set
  /// when a ray has nothing to do there (all 64 cells known, or the cube's first cell is
  /// outside the region). The coarse walk reads only this. Null for a region too large for
  /// it; the walk then asks the blocks.
  std::unique_ptr<uint64_t[], FreeDeleter> done_;
  Eigen::Vector3i cube_lo_, cube_n_;
  long cube_nx_ = 0, cube_nxy_ = 0;
  void SetCubeDone(int cx, int cy, int cz);
  void CopyFrom(const ObservedMap& o);
  long grid_count_ = 0, done_words_ = 0;
  size_t free_count_ = 0;
  std::unique_ptr<Cloud> cloud_;
  std::unique_ptr<octomap::OcTree> tree_;
  mutable bool tree_dirty_ = false;
};

template <class F>
void ObservedMap::ForEachKnownCube(F&& f) const {
  for (const auto& b : blocks_) {
    for (int cube = 0; cube < 64; ++cube) {
      if (b->known[cube] == 0) continue;
      f(b->bx * 4 + cube % 4, b->by * 4 + (cube / 4) % 4, b->bz * 4 + cube / 16, b->known[cube],
        b->occ[cube]);
    }
  }
}

}  // namespace skystop
