// The simulated building: walls, columns and the tags placed on them.
//
// Frames: map, z up, floor at z = 0; 2-D points are (x, y) in metres. Walls
// and columns are of infinite height, so that occlusion is a 2-D test.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "visualloc/map/tag_map.h"
#include "visualloc/sim/scenario.h"

namespace visualloc {

class World {
 public:
  World() = default;
  World(std::vector<WallSpec> walls, std::vector<ColumnSpec> columns)
      : walls_(std::move(walls)), columns_(std::move(columns)) {}
  explicit World(const WorldSpec& spec) : World(spec.walls, spec.columns) {}

  const std::vector<WallSpec>& walls() const { return walls_; }
  const std::vector<ColumnSpec>& columns() const { return columns_; }

  // True when the straight line from a to b (2-D, metres) crosses a wall or
  // enters a column. The last millimetre before b is not tested, so that a
  // point on a surface (a tag) does not hide itself.
  bool blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b) const;

 private:
  std::vector<WallSpec> walls_;
  std::vector<ColumnSpec> columns_;
};

// Places the tags as the rules say (scenario.h, TagPlacementSpec): ids from
// first_id in order (wall rows first, then column rules), each tag's face
// standoff_m in front of its surface, its z axis along the face normal and
// its y axis up. Throws InputError (file = source_file) when a rule names an
// unknown wall or column or two tags would share an id.
TagMap placeTags(const WorldSpec& spec, const std::string& source_file = "");

// world.yaml: the walls and columns (the same keys as a scenario's `world`,
// without `tags`), written next to map.yaml by the simulator so that plots
// can draw the building. loadWorldYaml is strict (InputError with file,
// line and key).
void saveWorldYaml(const World& world, const std::string& path);
World loadWorldYaml(const std::string& path);

}  // namespace visualloc
