// Downwash of each rotor module on the other links (spidar/sim/effects/downwash.hpp).
#include "spidar/sim/effects/downwash.hpp"

#include <algorithm>
#include <cmath>

#include "spidar/sim/simulation_config.hpp"

namespace spidar {
namespace {

// The segment of a description link: the nearest link at or above it reached by a leg
// joint (a junction or leg link), or the root. A rotor's own segment carries its module.
int segment_of(const RobotDescription& d, int link) {
  while (link > 0 || d.links[link].parent_joint >= 0) {
    const int j = d.links[link].parent_joint;
    if (j < 0) break;
    if (d.joints[j].role == JointRole::Leg) return link;
    link = d.joints[j].parent_link;
  }
  return link;
}

}  // namespace

double ray_entry(const CollisionShape& shape, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) {
  double t0 = 0.0, t1 = t_max;
  // Clip [t0, t1] to the slab lo <= o_i + t d_i <= hi.
  auto slab = [&](double oi, double di, double lo, double hi) {
    if (std::abs(di) < 1e-15) return oi >= lo && oi <= hi;
    double a = (lo - oi) / di, b = (hi - oi) / di;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
  };
  // Clip to the inside of |p_xy| <= r (the whole space if `planar` is false: a sphere uses xyz).
  auto round = [&](const Eigen::Vector3d& oo, const Eigen::Vector3d& dd, double r) {
    const double a = dd.squaredNorm(), b = oo.dot(dd), c = oo.squaredNorm() - r * r;
    if (a < 1e-30) return c <= 0.0;
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;
    const double root = std::sqrt(disc);
    t0 = std::max(t0, (-b - root) / a);
    t1 = std::min(t1, (-b + root) / a);
    return t0 <= t1;
  };
  bool hit = false;
  switch (shape.type) {
    case CollisionShape::Type::Sphere:
      hit = round(o, d, shape.radius);
      break;
    case CollisionShape::Type::Cylinder:
      hit = slab(o.z(), d.z(), -0.5 * shape.length, 0.5 * shape.length) &&
            round(Eigen::Vector3d(o.x(), o.y(), 0.0), Eigen::Vector3d(d.x(), d.y(), 0.0), shape.radius);
      break;
    case CollisionShape::Type::Box:
      hit = slab(o.x(), d.x(), -0.5 * shape.size.x(), 0.5 * shape.size.x()) &&
            slab(o.y(), d.y(), -0.5 * shape.size.y(), 0.5 * shape.size.y()) &&
            slab(o.z(), d.z(), -0.5 * shape.size.z(), 0.5 * shape.size.z());
      break;
  }
  return hit ? t0 : -1.0;
}

std::vector<Eigen::Vector2d> jet_disc_points(double radius) {
  std::vector<Eigen::Vector2d> points{Eigen::Vector2d::Zero()};
  // Ring k holds 6k points; the first k rings and the centre hold 1 + 3k(k+1) of 37, so
  // ring k's annulus spans r^2 in [1 + 3k(k-1), 1 + 3k(k+1)] / 37 R^2: each ring sits at
  // the radius that halves its annulus' area, r^2 = (1 + 3k^2) / 37 R^2.
  for (int ring = 1; ring <= 3; ++ring) {
    const double r = radius * std::sqrt((1.0 + 3.0 * ring * ring) / 37.0);
    const int n = 6 * ring;
    for (int k = 0; k < n; ++k) {
      const double a = 2.0 * M_PI * k / n;
      points.emplace_back(r * std::cos(a), r * std::sin(a));
    }
  }
  return points;
}

Eigen::Vector3d jet_ray_direction(const Eigen::Vector2d& p, double radius, double spread) {
  return Eigen::Vector3d(spread * p.x() / radius, spread * p.y() / radius, -1.0).normalized();
}

std::unique_ptr<Downwash> Downwash::make(const SimulationConfig& cfg, const RobotModel&) {
  if (!cfg.downwash) return nullptr;
  return std::make_unique<Downwash>(cfg, cfg.rotor_radius);
}

Downwash::Downwash(const Settings& settings, double rotor_radius) : settings_(settings), radius_(rotor_radius) {}

// The other links' visual primitives in their body frames, per rotor the segment (leg link,
// junction or base) it is mounted on, the rays' start points and directions in its thrust frame.
void Downwash::attach(const SimView& view) {
  const RobotDescription& d = view.model().description();
  obstacles_.clear();
  for (int l = 0; l < static_cast<int>(d.links.size()); ++l) {
    const Eigen::Isometry3d X_IL = view.link_in_body(l);
    for (const CollisionShape& v : d.links[l].visuals) {
      Obstacle o;
      o.body = view.body_of_link(l);
      o.segment = segment_of(d, l);
      o.shape = v;
      o.shape.X_LS = X_IL * v.X_LS;
      o.bound = v.type == CollisionShape::Type::Box      ? 0.5 * v.size.norm()
                : v.type == CollisionShape::Type::Sphere ? v.radius
                                                         : std::hypot(v.radius, 0.5 * v.length);
      obstacles_.push_back(o);
    }
  }
  const int nr = view.model().num_rotors();
  rotor_segment_.resize(nr);
  for (int r = 0; r < nr; ++r) rotor_segment_[r] = segment_of(d, d.rotors[r].link);
  points_ = jet_disc_points(radius_);
  dirs_.clear();
  for (const auto& p : points_) dirs_.push_back(jet_ray_direction(p, radius_, settings_.downwash_spread));
  hits_.assign(nr, {});
  int bodies = 0;
  for (const Obstacle& o : obstacles_) bodies = std::max(bodies, o.body + 1);
  body_poses_.resize(bodies);
}

void Downwash::reset(const ResetState&, const SimView&) {
  for (auto& hits : hits_) hits.clear();
}

void Downwash::prepare(const SimView& view) {
  if (view.steps() % settings_.downwash_interval == 0) cast(view);
}

void Downwash::cast(const SimView& view) {
  const double R = radius_, L = settings_.downwash_length;
  // The bodies' poses and each near obstacle's frame, once per cast (not per ray).
  for (size_t b = 0; b < body_poses_.size(); ++b) body_poses_[b] = view.body_pose(static_cast<int>(b));
  for (size_t r = 0; r < hits_.size(); ++r) {
    hits_[r].clear();
    const Eigen::Isometry3d X_WF = view.rotor_pose(static_cast<int>(r));
    const Eigen::Vector3d o = X_WF.translation(), axis = -X_WF.linear().col(2);
    // Obstacles whose bounding sphere reaches the jet's cone.
    near_.clear();
    for (int k = 0; k < static_cast<int>(obstacles_.size()); ++k) {
      const Obstacle& ob = obstacles_[k];
      if (ob.segment == rotor_segment_[r]) continue;
      const Eigen::Isometry3d& X_WI = body_poses_[ob.body];
      const Eigen::Vector3d c = X_WI * ob.shape.X_LS.translation() - o;
      const double s = c.dot(axis);
      if (s < -ob.bound || s > L + ob.bound) continue;
      if ((c - s * axis).norm() > R + settings_.downwash_spread * std::max(s, 0.0) + ob.bound) continue;
      const Eigen::Isometry3d X_WS = X_WI * ob.shape.X_LS;
      near_.push_back({k, X_WS, X_WS.inverse()});
    }
    if (near_.empty()) continue;
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector3d p = X_WF * Eigen::Vector3d(points_[i].x(), points_[i].y(), 0.0);
      const Eigen::Vector3d dir = X_WF.linear() * dirs_[i];
      double t_max = L;
      if (dir.z() < 0.0) t_max = std::min(t_max, std::max(0.0, p.z()) / -dir.z());  // the floor
      double best = -1.0;
      int best_k = -1;
      for (const Near& n : near_) {
        const Eigen::Vector3d o_S = n.X_SW * p, d_S = n.X_WS.linear().transpose() * dir;
        const double t = ray_entry(obstacles_[n.k].shape, o_S, d_S, best >= 0.0 ? best : t_max);
        if (t >= 0.0 && (best < 0.0 || t < best)) {
          best = t;
          best_k = n.k;
        }
      }
      if (best_k < 0) continue;
      const int body = obstacles_[best_k].body;
      hits_[r].push_back({body, view.point_in_body(body, Eigen::Vector3d(p + best * dir)),
                          view.direction_in_body(body, dir)});
    }
  }
}

void Downwash::rotor_push(int rotor, double thrust, SimView& view) {
  if (hits_[rotor].empty()) return;
  // Each ray's share of the jet: C_d q A / n with q = T / (2 A).
  const double f = settings_.downwash_drag_coefficient * thrust / (2.0 * static_cast<double>(points_.size()));
  for (const Hit& h : hits_[rotor]) view.add_body_force(h.body, h.d_I, f, h.p_I);
}

Eigen::VectorXd Downwash::blocked_fraction() const {
  Eigen::VectorXd out(hits_.size());
  for (size_t r = 0; r < hits_.size(); ++r)
    out[r] = static_cast<double>(hits_[r].size()) / static_cast<double>(points_.size());
  return out;
}

}  // namespace spidar
