#include "visualloc/sim/world.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "sim/scenario_yaml.h"
#include "visualloc/core/error.h"
#include "visualloc/io/atomic_file.h"

namespace visualloc {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Proper or touching intersection of segments p0-p1 and q0-q1.
bool segmentsIntersect(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, const Eigen::Vector2d& q0,
                       const Eigen::Vector2d& q1) {
  const Eigen::Vector2d r = p1 - p0, s = q1 - q0;
  const double denom = cross2(r, s);
  if (std::fabs(denom) < 1e-12) return false;  // parallel: a ray grazing along a wall is not blocked
  const double t = cross2(q0 - p0, s) / denom;
  const double u = cross2(q0 - p0, r) / denom;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

// Does the segment a-b enter the open box (slab test)?
bool segmentEntersBox(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const ColumnSpec& c) {
  const Eigen::Vector2d lo = c.center - 0.5 * c.size_m, hi = c.center + 0.5 * c.size_m;
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  for (int i = 0; i < 2; ++i) {
    if (std::fabs(d[i]) < 1e-12) {
      if (a[i] <= lo[i] || a[i] >= hi[i]) return false;
      continue;
    }
    double ta = (lo[i] - a[i]) / d[i], tb = (hi[i] - a[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  return true;
}

Pose3 tagPoseOnFace(const Eigen::Vector2d& point_on_face, const Eigen::Vector2d& normal, double height_m,
                    double standoff_m) {
  const Eigen::Vector3d z(normal.x(), normal.y(), 0.0);
  const Eigen::Vector3d y(0.0, 0.0, 1.0);
  Pose3 T = Pose3::Identity();
  T.linear().col(0) = y.cross(z);
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  const Eigen::Vector2d p = point_on_face + standoff_m * normal;
  T.translation() = Eigen::Vector3d(p.x(), p.y(), height_m);
  return T;
}

}  // namespace

bool World::blocked(const Eigen::Vector2d& a, const Eigen::Vector2d& b_in) const {
  const Eigen::Vector2d d = b_in - a;
  const double len = d.norm();
  if (len < 2e-3) return false;
  const Eigen::Vector2d b = a + d * ((len - 1e-3) / len);
  for (const auto& w : walls_)
    if (segmentsIntersect(a, b, w.from, w.to)) return true;
  for (const auto& c : columns_)
    if (segmentEntersBox(a, b, c)) return true;
  return false;
}

TagMap placeTags(const WorldSpec& spec, const std::string& file) {
  const TagPlacementSpec& t = spec.tags;
  TagMap map;
  map.default_family = t.family;
  map.default_size_m = t.size_m;
  int next_id = t.first_id;
  auto add = [&](const Pose3& T) {
    MapTag tag;
    tag.id = next_id++;
    tag.family = t.family;
    tag.size_m = t.size_m;
    tag.T_map_tag = T;
    if (!map.add(tag)) throw InputError(file, 0, "world.tags", "tag id " + std::to_string(tag.id) + " used twice");
  };
  for (std::size_t r = 0; r < t.wall_rows.size(); ++r) {
    const WallTagRow& row = t.wall_rows[r];
    const auto it = std::find_if(spec.walls.begin(), spec.walls.end(),
                                 [&](const WallSpec& w) { return w.name == row.wall; });
    if (it == spec.walls.end())
      throw InputError(file, 0, "world.tags.walls[" + std::to_string(r) + "].wall", "no wall called '" + row.wall + "'");
    const Eigen::Vector2d dir = (it->to - it->from).normalized();
    const double length = (it->to - it->from).norm();
    const Eigen::Vector2d normal = row.left_side ? Eigen::Vector2d(-dir.y(), dir.x()) : Eigen::Vector2d(dir.y(), -dir.x());
    const double end = row.end_m < 0.0 ? length - 0.3 : std::min(row.end_m, length - 0.15);
    std::size_t k = 0;
    for (double s = row.start_m; s <= end + 1e-9; s += row.spacing_m, ++k)
      add(tagPoseOnFace(it->from + s * dir, normal, row.heights_m[k % row.heights_m.size()], t.standoff_m));
  }
  for (std::size_t r = 0; r < t.column_rules.size(); ++r) {
    const ColumnTagRule& rule = t.column_rules[r];
    std::vector<const ColumnSpec*> cols;
    for (const auto& name : rule.columns) {
      for (const auto& c : spec.columns)
        if (name == "all" || c.name == name) cols.push_back(&c);
      if (name != "all" && (cols.empty() || cols.back()->name != name))
        throw InputError(file, 0, "world.tags.columns[" + std::to_string(r) + "].columns",
                         "no column called '" + name + "'");
    }
    for (const ColumnSpec* c : cols)
      for (const auto& face : rule.faces) {
        const int axis = face[1] == 'x' ? 0 : 1;
        const double sign = face[0] == '+' ? 1.0 : -1.0;
        Eigen::Vector2d normal = Eigen::Vector2d::Zero();
        normal[axis] = sign;
        const Eigen::Vector2d on_face = c->center + normal * (0.5 * c->size_m[axis]);
        for (double h : rule.heights_m) add(tagPoseOnFace(on_face, normal, h, t.standoff_m));
      }
  }
  return map;
}

void saveWorldYaml(const World& world, const std::string& path) {
  std::ostringstream out;
  out.precision(17);
  out << "# The simulated building (visualloc simulate): walls (vertical planes over\n"
         "# segments) and columns (boxes), map frame, metres. Tags are in map.yaml.\n";
  out << (world.walls().empty() ? "walls: []\n" : "walls:\n");
  for (const auto& w : world.walls())
    out << "  - {name: " << w.name << ", from: [" << w.from.x() << ", " << w.from.y() << "], to: [" << w.to.x()
        << ", " << w.to.y() << "]}\n";
  out << (world.columns().empty() ? "columns: []\n" : "columns:\n");
  for (const auto& c : world.columns())
    out << "  - {name: " << c.name << ", center: [" << c.center.x() << ", " << c.center.y() << "], size: ["
        << c.size_m.x() << ", " << c.size_m.y() << "]}\n";
  writeFileAtomically(path, out.str());
}

World loadWorldYaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "", "cannot open the world file");
  std::ostringstream text;
  text << in.rdbuf();
  using sim_internal::ScenarioNode;
  const ScenarioNode root = sim_internal::parseScenarioDocument(text.str(), path);
  const auto m = root.mapping({"walls", "columns"});
  std::vector<WallSpec> walls;
  std::vector<ColumnSpec> columns;
  m.on("walls", [&](const ScenarioNode& n) {
    for (const auto& e : n.list()) {
      const auto wm = e.mapping({"name", "from", "to"});
      walls.push_back(WallSpec{wm.required("name").string(), wm.required("from").vec2(), wm.required("to").vec2()});
    }
  });
  m.on("columns", [&](const ScenarioNode& n) {
    for (const auto& e : n.list()) {
      const auto cm = e.mapping({"name", "center", "size"});
      ColumnSpec c{cm.required("name").string(), cm.required("center").vec2(), cm.required("size").vec2()};
      if (c.size_m.minCoeff() <= 0.0) e.fail("column sizes must be > 0");
      columns.push_back(c);
    }
  });
  return World(walls, columns);
}

}  // namespace visualloc
