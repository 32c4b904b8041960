// Terrain, its primitives and the map (spidar/terrain/terrain.hpp, terrain_map.hpp).
#include "spidar/terrain/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "spidar/terrain/terrain_map.hpp"

namespace spidar {
namespace {

// A rough patch or heightfield may hold at most this many samples (a 2000 x 2000 grid): beyond
// it a typo in a resolution would allocate gigabytes.
constexpr double kMaxSamples = 4.0e6;

[[noreturn]] void refuse(const std::string& what) { throw ModelError(what); }

Eigen::Isometry3d planar_pose(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X.translation() = p;
  return X;
}

// Uniform in [-1, 1) from a 64-bit draw (a fixed mapping, so a seed gives the same ground on
// every platform).
double unit_draw(std::uint64_t& state) {
  // splitmix64
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

int stone_count(double extent, double stone, double gap) {
  return static_cast<int>(std::floor((extent + gap) / (stone + gap) + 1e-9));
}

TerrainGrid rough_grid(const TerrainRough& r) {
  TerrainGrid g;
  g.pose = planar_pose(r.position, r.yaw);
  g.cols = static_cast<int>(std::ceil(r.length / r.resolution - 1e-9)) + 1;
  g.rows = static_cast<int>(std::ceil(r.width / r.resolution - 1e-9)) + 1;
  g.spacing = r.resolution;
  g.friction = r.friction;
  // Value noise: uniform values on a lattice `wavelength` apart, smoothly interpolated.
  const double sx = (g.cols - 1) * g.spacing, sy = (g.rows - 1) * g.spacing;
  const int lx = static_cast<int>(std::ceil(sx / r.wavelength)) + 2;
  const int ly = static_cast<int>(std::ceil(sy / r.wavelength)) + 2;
  std::uint64_t state = r.seed;
  std::vector<double> lattice(static_cast<size_t>(lx) * ly);
  for (double& v : lattice) v = unit_draw(state);
  std::vector<double> noise(static_cast<size_t>(g.rows) * g.cols);
  double mean = 0.0;
  for (int i = 0; i < g.rows; ++i) {
    for (int j = 0; j < g.cols; ++j) {
      const double u = j * g.spacing / r.wavelength, v = i * g.spacing / r.wavelength;
      const int a = static_cast<int>(u), b = static_cast<int>(v);
      const double fu = smoothstep(u - a), fv = smoothstep(v - b);
      auto at = [&](int p, int q) { return lattice[static_cast<size_t>(q) * lx + p]; };
      const double n = (1 - fv) * ((1 - fu) * at(a, b) + fu * at(a + 1, b)) +
                       fv * ((1 - fu) * at(a, b + 1) + fu * at(a + 1, b + 1));
      noise[static_cast<size_t>(i) * g.cols + j] = n;
      mean += n;
    }
  }
  mean /= static_cast<double>(noise.size());
  double peak = 0.0;
  for (double& n : noise) {
    n -= mean;
    peak = std::max(peak, std::abs(n));
  }
  if (peak <= 0.0) peak = 1.0;
  g.heights.resize(noise.size());
  for (int i = 0; i < g.rows; ++i) {
    for (int j = 0; j < g.cols; ++j) {
      const size_t k = static_cast<size_t>(i) * g.cols + j;
      double blend = 1.0;
      if (r.border > 0.0) {
        const double edge = std::min({j * g.spacing, sx - j * g.spacing, i * g.spacing, sy - i * g.spacing});
        blend = smoothstep(edge / r.border);
      }
      g.heights[k] = blend * r.amplitude * (1.0 + noise[k] / peak);
    }
  }
  return g;
}

TerrainGrid heightfield_grid(const TerrainHeightfield& h) {
  TerrainGrid g;
  g.pose = planar_pose(h.position, h.yaw);
  g.rows = h.rows;
  g.cols = h.cols;
  g.spacing = h.spacing;
  g.friction = h.friction;
  g.heights.resize(static_cast<size_t>(h.heights.size()));
  for (Eigen::Index k = 0; k < h.heights.size(); ++k) g.heights[static_cast<size_t>(k)] = h.scale * h.heights[k];
  return g;
}

// ---- The surface of each primitive at a point of its own frame ----

bool solid_top(const TerrainSolid& s, const Eigen::Vector3d& p_local, double& z, Eigen::Vector3d& n_local) {
  const double hx = 0.5 * s.size.x(), hy = 0.5 * s.size.y();
  if (std::abs(p_local.x()) > hx || std::abs(p_local.y()) > hy) return false;
  if (s.shape == TerrainSolid::Shape::Box) {
    z = s.size.z();
    n_local = Eigen::Vector3d::UnitZ();
  } else {
    const double slope = s.size.z() / s.size.x();
    z = slope * (p_local.x() + hx);
    n_local = Eigen::Vector3d(-slope, 0.0, 1.0).normalized();
  }
  return true;
}

bool grid_top(const TerrainGrid& g, const Eigen::Vector3d& p_local, double& z, Eigen::Vector3d& n_local) {
  const double u = p_local.x() / g.spacing + 0.5 * (g.cols - 1);
  const double v = p_local.y() / g.spacing + 0.5 * (g.rows - 1);
  if (!(u >= 0.0 && u <= g.cols - 1 && v >= 0.0 && v <= g.rows - 1)) return false;
  const int j = std::min(static_cast<int>(u), g.cols - 2), i = std::min(static_cast<int>(v), g.rows - 2);
  const double fu = u - j, fv = v - i;
  auto h = [&](int row, int col) { return g.heights[static_cast<size_t>(row) * g.cols + col]; };
  const double h00 = h(i, j), h10 = h(i, j + 1), h01 = h(i + 1, j), h11 = h(i + 1, j + 1);
  double du, dv;  // height change per cell along u and v
  if (fu + fv <= 1.0) {  // the triangle (i, j), (i + 1, j), (i, j + 1)
    du = h10 - h00;
    dv = h01 - h00;
    z = h00 + fu * du + fv * dv;
  } else {  // the triangle (i, j + 1), (i + 1, j), (i + 1, j + 1)
    du = h11 - h01;
    dv = h11 - h10;
    z = h11 - (1.0 - fu) * du - (1.0 - fv) * dv;
  }
  n_local = Eigen::Vector3d(-du / g.spacing, -dv / g.spacing, 1.0).normalized();
  return true;
}

}  // namespace

void TerrainSteppingStones::check_relations(const std::string& prefix) const {
  if (stone_count(length, stone, gap) < 1 || stone_count(width, stone, gap) < 1) {
    std::ostringstream os;
    os << prefix << "stone = " << stone << " m must fit the field (length " << length << " m, width " << width << " m)";
    refuse(os.str());
  }
  const double n = static_cast<double>(stone_count(length, stone, gap)) * stone_count(width, stone, gap);
  if (n > 1.0e5) {
    std::ostringstream os;
    os << prefix << "stone = " << stone << " m makes " << n << " stones (at most 100000)";
    refuse(os.str());
  }
}

void TerrainRough::check_relations(const std::string& prefix) const {
  const double n = (std::ceil(length / resolution) + 1) * (std::ceil(width / resolution) + 1);
  if (n > kMaxSamples) {
    std::ostringstream os;
    os << prefix << "resolution = " << resolution << " m makes " << n << " samples (at most " << kMaxSamples << ")";
    refuse(os.str());
  }
  if (resolution > wavelength) {
    std::ostringstream os;
    os << prefix << "resolution = " << resolution << " m must be at most wavelength (" << wavelength << " m)";
    refuse(os.str());
  }
}

void TerrainHeightfield::check_relations(const std::string& prefix) const {
  if (static_cast<double>(rows) * cols > kMaxSamples) {
    std::ostringstream os;
    os << prefix << "rows x cols = " << rows << " x " << cols << " must be at most " << kMaxSamples << " samples";
    refuse(os.str());
  }
  if (heights.size() != static_cast<Eigen::Index>(rows) * cols) {
    std::ostringstream os;
    os << prefix << "heights has " << heights.size() << " values; rows x cols = " << rows << " x " << cols
       << " needs " << static_cast<long long>(rows) * cols;
    refuse(os.str());
  }
}

bool Terrain::flat() const {
  return plane && boxes.empty() && slopes.empty() && stairs.empty() && stepping_stones.empty() && rough.empty() &&
         heightfields.empty();
}

void Terrain::validate(const std::string& prefix) const { validate_fields(*this, prefix); }

TerrainGeometry build_geometry(const Terrain& t) {
  t.validate();
  TerrainGeometry g;
  g.plane = t.plane;
  auto name = [&](const char* list, size_t i) {
    g.names.push_back(std::string(list) + "[" + std::to_string(i) + "]");
    return static_cast<int>(g.names.size()) - 1;
  };
  auto box = [&](const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, double friction, int element) {
    TerrainSolid s;
    s.pose = pose;
    s.size = size;
    s.friction = friction;
    s.element = element;
    g.solids.push_back(s);
  };
  for (size_t i = 0; i < t.boxes.size(); ++i) {
    const TerrainBox& b = t.boxes[i];
    box(planar_pose(b.position, b.yaw), b.size, b.friction, name("boxes", i));
  }
  for (size_t i = 0; i < t.slopes.size(); ++i) {
    const TerrainSlope& s = t.slopes[i];
    const Eigen::Isometry3d X = planar_pose(s.start, s.yaw);
    TerrainSolid w;
    w.shape = TerrainSolid::Shape::Wedge;
    w.pose = X * Eigen::Translation3d(0.5 * s.length, 0.0, 0.0);
    w.size = Eigen::Vector3d(s.length, s.width, s.length * std::tan(s.angle));
    w.friction = s.friction;
    w.element = name("slopes", i);
    g.solids.push_back(w);
  }
  for (size_t i = 0; i < t.stairs.size(); ++i) {
    const TerrainStairs& s = t.stairs[i];
    const Eigen::Isometry3d X = planar_pose(s.start, s.yaw);
    const int element = name("stairs", i);
    // Each step a box from the foot of the flight up to its tread, so no gap lies below it.
    for (int k = 0; k < s.steps; ++k)
      box(X * Eigen::Translation3d((k + 0.5) * s.run, 0.0, 0.0), Eigen::Vector3d(s.run, s.width, (k + 1) * s.rise),
          s.friction, element);
  }
  for (size_t i = 0; i < t.stepping_stones.size(); ++i) {
    const TerrainSteppingStones& s = t.stepping_stones[i];
    const Eigen::Isometry3d X = planar_pose(s.position, s.yaw);
    const int element = name("stepping_stones", i);
    const int nx = stone_count(s.length, s.stone, s.gap), ny = stone_count(s.width, s.stone, s.gap);
    const double pitch = s.stone + s.gap;
    for (int a = 0; a < nx; ++a)
      for (int b = 0; b < ny; ++b)
        box(X * Eigen::Translation3d((a - 0.5 * (nx - 1)) * pitch, (b - 0.5 * (ny - 1)) * pitch, 0.0),
            Eigen::Vector3d(s.stone, s.stone, s.height), s.friction, element);
  }
  auto add_grid = [&](TerrainGrid grid, int element) {
    grid.element = element;
    const auto [lo, hi] = std::minmax_element(grid.heights.begin(), grid.heights.end());
    grid.lowest = *lo;
    grid.highest = *hi;
    g.grids.push_back(std::move(grid));
  };
  for (size_t i = 0; i < t.rough.size(); ++i) add_grid(rough_grid(t.rough[i]), name("rough", i));
  for (size_t i = 0; i < t.heightfields.size(); ++i) add_grid(heightfield_grid(t.heightfields[i]), name("heightfields", i));
  return g;
}

// ---------------------------------------------------------------------------------------
// TerrainMap

TerrainMap::TerrainMap(const Terrain& terrain)
    : terrain_(terrain), geometry_(build_geometry(terrain)), flat_(terrain.flat()) {}

TerrainSample TerrainMap::sample(double x, double y) const {
  TerrainSample out;
  if (geometry_.plane) {
    out.found = true;
    out.height = 0.0;
  }
  auto consider = [&](const Eigen::Isometry3d& pose, int element, auto&& top) {
    // The frames are a yaw and a translation: the point in the frame, in closed form.
    const Eigen::Matrix3d& R = pose.linear();
    const Eigen::Vector3d d(x - pose.translation().x(), y - pose.translation().y(), 0.0);
    const Eigen::Vector3d p_local(R(0, 0) * d.x() + R(1, 0) * d.y(), R(0, 1) * d.x() + R(1, 1) * d.y(), 0.0);
    double z;
    Eigen::Vector3d n;
    if (!top(p_local, z, n)) return;
    z += pose.translation().z();
    if (out.found && !(z > out.height)) return;
    out.found = true;
    out.height = z;
    out.normal = R * n;
    out.element = element;
  };
  for (const TerrainSolid& s : geometry_.solids)
    consider(s.pose, s.element, [&](const Eigen::Vector3d& p, double& z, Eigen::Vector3d& n) { return solid_top(s, p, z, n); });
  for (const TerrainGrid& g : geometry_.grids)
    consider(g.pose, g.element, [&](const Eigen::Vector3d& p, double& z, Eigen::Vector3d& n) { return grid_top(g, p, z, n); });
  return out;
}

std::string TerrainMap::element_at(double x, double y) const {
  const TerrainSample s = sample(x, y);
  if (!s.found) return "";
  return s.element < 0 ? "plane" : geometry_.names[static_cast<size_t>(s.element)];
}

}  // namespace spidar
