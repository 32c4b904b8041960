#include "spidar/gait/creeping_gait.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace spidar {
namespace {

std::string point_text(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return os.str();
}

}  // namespace

const char* to_string(GaitPhase phase) {
  switch (phase) {
    case GaitPhase::Stand: return "stand";
    case GaitPhase::Lift: return "lift";
    case GaitPhase::Swing: return "swing";
    case GaitPhase::Lower: return "lower";
    case GaitPhase::TorsoShift: return "torso_shift";
    case GaitPhase::Done: return "done";
    case GaitPhase::Unload: return "unload";
    case GaitPhase::Load: return "load";
  }
  return "?";
}

void GaitConfig::validate() const {
  validate_fields(*this, "gait.");
  // A walk's own parameters.
  if (cycles < 0) refuse_field("cycles", cycles, "", ">= 0");
  if (!(stride >= 0.0) || !std::isfinite(stride)) refuse_field("stride", stride, "m", ">= 0 and finite");
  if (!std::isfinite(direction)) refuse_field("direction", direction, "rad", "finite");
}

CreepingGait::CreepingGait(const RobotModel& model, const GaitConfig& config, const Eigen::VectorXd& q_stand,
                           double base_height)
    : model_(&model), cfg_(config), ik_(model), height_(base_height),
      R_IB_(Eigen::AngleAxisd(-config.direction, Eigen::Vector3d::UnitZ()).toRotationMatrix()), data_(model),
      work_(model.neutral_state()) {
  cfg_.validate();
  const int nc = ik_.num_legs();
  if (nc < 4) {
    // One leg in the air leaves the others as the support: two feet are a line, not a polygon.
    std::ostringstream os;
    os << "the static creeping gait needs at least 4 legs (3 in stance while one steps); "
       << model.description().source << " has " << nc;
    throw ModelError(os.str());
  }
  // Order: front legs left to right, the torso, rear legs right to left (x > 0 is front).
  std::vector<int> front, rear;
  foothold_.resize(3, nc);
  for (int c = 0; c < nc; ++c) {
    foothold_.col(c) = R_IB_ * ik_.contact_point(c, q_stand);
    (foothold_(0, c) > 0.0 ? front : rear).push_back(c);
  }
  std::sort(front.begin(), front.end(), [&](int a, int b) { return foothold_(1, a) > foothold_(1, b); });
  std::sort(rear.begin(), rear.end(), [&](int a, int b) { return foothold_(1, a) < foothold_(1, b); });
  sequence_ = front;
  sequence_.push_back(-1);
  sequence_.insert(sequence_.end(), rear.begin(), rear.end());
  // Footholds and torso in the walking frame: floor at z = 0, base at (0, 0, height).
  base_ = Eigen::Vector3d(0.0, 0.0, base_height);
  for (int c = 0; c < nc; ++c) foothold_.col(c) += base_;
  foothold_.row(2).setZero();
  planned_ = foothold_;
  R_ref_.assign(nc, Eigen::Matrix3d::Identity());
  set_reference_rotations(q_stand);

  cmd_.q_target = q_stand;
  cmd_.stance.assign(nc, true);
  cmd_.load = Eigen::VectorXd::Ones(nc);
  cmd_.torso_target_W = base_;
  cmd_.phase = cfg_.cycles > 0 ? GaitPhase::Stand : GaitPhase::Done;
}

void CreepingGait::set_terrain(const TerrainMap* map, const Eigen::Vector3d& origin_W, const Eigen::Matrix3d& R_WI) {
  terrain_ = map && !map->flat() ? map : nullptr;
  origin_W_ = origin_W;
  R_WI_ = R_WI;
  if (!terrain_) return;
  for (int c = 0; c < ik_.num_legs(); ++c) {
    foothold_(2, c) = foothold_height(c, foothold_(0, c), foothold_(1, c));
    planned_(2, c) = foothold_(2, c);
  }
  start_support_ = planned_.row(2).mean();
  plan_terrain();
}

std::string CreepingGait::describe_foot(int leg) const {
  return "foot " + std::to_string(leg) + " ('" + model_->foot_names()[leg] + "')";
}

bool CreepingGait::safe_foothold(double x, double y) const {
  if (!terrain_) return true;
  const Eigen::Vector3d c = to_world(Eigen::Vector3d(x, y, 0.0));
  const TerrainSample centre = terrain_->sample(c.x(), c.y());
  if (!centre.found) return false;
  if (cfg_.edge_margin <= 0.0) return true;
  // Two rings of 16 points (the margin and half of it): within the margin a step's edge, a gap
  // or a wall departs from the plane of the surface under the foot.
  const Eigen::Vector3d& n = centre.normal;
  for (double ring : {0.5, 1.0}) {
    for (int k = 0; k < 16; ++k) {
      const double a = k * M_PI / 8.0;
      const double dx = ring * cfg_.edge_margin * std::cos(a), dy = ring * cfg_.edge_margin * std::sin(a);
      const TerrainSample s = terrain_->sample(c.x() + dx, c.y() + dy);
      if (!s.found) return false;
      const double on_plane = centre.height - (n.x() * dx + n.y() * dy) / n.z();
      if (std::abs(s.height - on_plane) > cfg_.edge_height) return false;
    }
  }
  return true;
}

std::string CreepingGait::reach_problem(int leg, const Eigen::Vector3d& foothold, const Eigen::Vector3d& base,
                                        double lift) const {
  const Eigen::Vector3d p_B = R_IB_.transpose() * (foothold - base);
  std::ostringstream os;
  const LegKinematics::Reach r = ik_.reach(leg, p_B);
  if (!r.within()) {
    os << "from the torso at " << point_text(to_world(base)) << " in W its sphere's centre would be " << r.distance
       << " m from the hip pitch axis; the leg reaches " << r.shortest << " to " << r.longest << " m";
    return os.str();
  }
  Eigen::VectorXd q = cmd_.q_target;
  ik_.solve(leg, p_B, q);
  const LegJoints& j = ik_.joints(leg);
  const Eigen::VectorXd lower = model_->joint_lower(), upper = model_->joint_upper();
  const auto names = model_->joint_names();
  for (int k : {j.hip_yaw, j.hip_pitch, j.knee_pitch, -1}) {
    // -1: the inner pitch lifted for the swing above the foothold.
    const int joint = k < 0 ? j.hip_pitch : k;
    if (k < 0 && lift == 0.0) break;
    const double value = k < 0 ? q[joint] - lift : q[joint];
    if (value >= lower[joint] && value <= upper[joint]) continue;
    os << "from the torso at " << point_text(to_world(base)) << " in W joint '" << names[joint] << "' would be at "
       << value << " rad" << (k < 0 ? " (lifted for the swing)" : "") << ", outside its range [" << lower[joint]
       << ", " << upper[joint] << "] rad";
    return os.str();
  }
  return "";
}

Eigen::Vector3d CreepingGait::place_foothold(int leg, const Eigen::Vector3d& nominal, const Eigen::Vector3d& base,
                                             int cycle) const {
  // Candidates on a 1 cm grid within foothold_search of the plan, nearest first.
  constexpr double kStep = 0.01;  // m
  const int n = static_cast<int>(std::floor(cfg_.foothold_search / kStep + 1e-9));
  std::vector<std::pair<int, int>> offsets;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      if (a * a + b * b <= n * n) offsets.emplace_back(a, b);
  std::stable_sort(offsets.begin(), offsets.end(), [](const auto& u, const auto& v) {
    return u.first * u.first + u.second * u.second < v.first * v.first + v.second * v.second;
  });
  // The torso after the next shift (none after a rear leg's last step).
  const auto torso = std::find(sequence_.begin(), sequence_.end(), -1);
  const bool front = std::find(sequence_.begin(), torso, leg) != torso;
  const bool shift_follows = front || cycle + 1 < cfg_.cycles;
  const Eigen::Vector3d shifted = base + Eigen::Vector3d(cfg_.stride, 0.0, 0.0);
  std::string problem;
  Eigen::Vector3d nearest_safe = Eigen::Vector3d::Zero();
  for (const auto& [a, b] : offsets) {
    const double x = nominal.x() + a * kStep, y = nominal.y() + b * kStep;
    if (!safe_foothold(x, y)) continue;
    const Eigen::Vector3d p(x, y, foothold_height(leg, x, y));
    std::string why = reach_problem(leg, p, base, lift_of(leg));
    if (why.empty() && shift_follows) why = reach_problem(leg, p, shifted, 0.0);
    if (why.empty()) return p;
    if (problem.empty()) {
      problem = why;
      nearest_safe = p;
    }
  }
  std::ostringstream os;
  os << "creeping gait, cycle " << cycle + 1 << ": " << describe_foot(leg);
  if (problem.empty()) {
    os << " has no safe foothold within foothold_search = " << cfg_.foothold_search << " m of its plan "
       << point_text(to_world(nominal)) << " in W: every point there lies within edge_margin = " << cfg_.edge_margin
       << " m of an edge or a gap, or over no ground";
  } else {
    os << ": the nearest safe foothold to its plan, " << point_text(to_world(nearest_safe))
       << " in W, is out of reach (and every safe one within foothold_search = " << cfg_.foothold_search
       << " m): " << problem;
  }
  throw ModelError(os.str());
}

void CreepingGait::plan_terrain() {
  const int nc = ik_.num_legs();
  plan_.assign(static_cast<size_t>(cfg_.cycles) * nc, Eigen::Vector3d::Zero());
  Eigen::Matrix3Xd nominal = planned_, feet = planned_;
  Eigen::Vector3d base = base_;
  for (int cycle = 0; cycle < cfg_.cycles; ++cycle) {
    for (int leg : sequence_) {
      if (leg >= 0) {
        nominal(0, leg) += cfg_.stride;
        feet.col(leg) = place_foothold(leg, nominal.col(leg), base, cycle);
        plan_[static_cast<size_t>(cycle) * nc + leg] = feet.col(leg);
        continue;
      }
      // The torso shift (as start_step plans it): every foot reached from the torso's new place.
      base.x() += cfg_.stride;
      base.z() = height_ + (feet.row(2).mean() - start_support_);
      for (int c = 0; c < nc; ++c) {
        const std::string why = reach_problem(c, feet.col(c), base, 0.0);
        if (why.empty()) continue;
        std::ostringstream os;
        os << "creeping gait, cycle " << cycle + 1 << ": " << describe_foot(c) << " at its foothold "
           << point_text(to_world(feet.col(c))) << " in W is out of reach after the torso shift: " << why;
        throw ModelError(os.str());
      }
    }
  }
}

double CreepingGait::foothold_height(int leg, double x, double y) const {
  if (!terrain_) return 0.0;
  const Eigen::Vector3d p_W = origin_W_ + R_WI_ * Eigen::Vector3d(x, y, 0.0);
  const TerrainSample s = terrain_->sample(p_W.x(), p_W.y());
  if (!s.found) {
    std::ostringstream os;
    os << "creeping gait: no ground under the foothold of foot " << leg << " at (" << p_W.x() << ", " << p_W.y()
       << ") in W";
    throw ModelError(os.str());
  }
  return terrain_->resting_height(p_W.x(), p_W.y(), model_->description().feet[leg].radius) - origin_W_.z();
}

void CreepingGait::set_reference_rotations(const Eigen::VectorXd& q, int leg) {
  work_.q = q;
  spidar::update(*model_, work_, data_);
  const auto& feet = model_->description().feet;
  for (int c = 0; c < ik_.num_legs(); ++c)
    if (leg < 0 || c == leg) R_ref_[c] = data_.X_BL[feet[c].link].linear();
}

void CreepingGait::solve_all(const Eigen::Vector3d& base) {
  const int nc = ik_.num_legs();
  for (int c = 0; c < nc; ++c) ik_.solve(c, R_IB_.transpose() * (foothold_.col(c) - base), cmd_.q_target);
  if (!cfg_.rolling_feet) return;
  // Rolling without slip: the contact point moves by r (dphi x z), dphi the foot link's
  // rotation since its foothold was set. Fixed point: solve, roll, solve again.
  const auto& feet = model_->description().feet;
  for (int iteration = 0; iteration < 3; ++iteration) {
    work_.q = cmd_.q_target;
    spidar::update(*model_, work_, data_);
    for (int c = 0; c < nc; ++c) {
      if (!cmd_.stance[c]) continue;
      const Eigen::AngleAxisd turn(data_.X_BL[feet[c].link].linear() * R_ref_[c].transpose());
      const Eigen::Vector3d dphi = R_IB_ * (turn.angle() * turn.axis());
      const Eigen::Vector3d rolled = foothold_.col(c) + feet[c].radius * dphi.cross(Eigen::Vector3d::UnitZ());
      ik_.solve(c, R_IB_.transpose() * (rolled - base), cmd_.q_target);
    }
  }
}

bool CreepingGait::reached(const Eigen::VectorXd& q, int leg) const {
  auto close = [&](int j) { return std::abs(q[j] - cmd_.q_target[j]) < cfg_.reach_tolerance; };
  if (leg >= 0) {
    const LegJoints& j = ik_.joints(leg);
    return close(j.hip_yaw) && close(j.hip_pitch) && close(j.knee_pitch);
  }
  for (int j = 0; j < q.size(); ++j)
    if (!close(j)) return false;
  return true;
}

void CreepingGait::start_step(double t) {
  phase_start_ = t;
  const int leg = sequence_[step_];
  cmd_.leg = leg;
  if (leg < 0) {
    // Torso shift: all feet stay, the base moves one stride.
    cmd_.phase = GaitPhase::TorsoShift;
    shift_from_ = base_;
    shift_to_ = base_ + Eigen::Vector3d(cfg_.stride, 0.0, 0.0);
    if (terrain_) shift_to_.z() = height_ + (planned_.row(2).mean() - start_support_);
    shift_time_ = cfg_.stride / cfg_.torso_speed;
    return;
  }
  if (cfg_.load_transfer_time > 0.0) {
    cmd_.phase = GaitPhase::Unload;  // the foot's load goes to the others and the rotors first
    return;
  }
  lift(t);
}

void CreepingGait::lift(double t) {
  // Lift: the inner pitch alone, the foot leaves the floor (contact set 4 -> 3).
  const int leg = cmd_.leg;
  phase_start_ = t;
  cmd_.phase = GaitPhase::Lift;
  cmd_.stance[leg] = false;
  cmd_.load[leg] = 1.0;
  cmd_.q_target[ik_.joints(leg).hip_pitch] -= lift_of(leg);
}

void CreepingGait::next_step(double t) {
  step_ = (step_ + 1) % static_cast<int>(sequence_.size());
  if (step_ == 0) ++cmd_.cycle;
  if (cmd_.cycle >= cfg_.cycles) {
    cmd_.phase = GaitPhase::Done;
    cmd_.leg = -1;
  } else {
    start_step(t);
  }
}


double CreepingGait::lift_of(int leg) const {
  // Front legs come before the torso shift in the sequence.
  const auto torso = std::find(sequence_.begin(), sequence_.end(), -1);
  return std::find(sequence_.begin(), torso, leg) != torso ? cfg_.front_lift_angle : cfg_.lift_angle;
}

void CreepingGait::take_measured_foothold(int leg, const Eigen::Matrix3Xd* contacts_walk) {
  if (!cfg_.feedback_footholds || contacts_walk == nullptr) return;
  foothold_.col(leg) = contacts_walk->col(leg);
  if (!terrain_) foothold_(2, leg) = 0.0;  // on the floor (on terrain: where it was measured)
  ik_.solve(leg, R_IB_.transpose() * (foothold_.col(leg) - base_), cmd_.q_target);
}

const GaitCommand& CreepingGait::update(double t, const Eigen::VectorXd& q, const Eigen::VectorXd& qdot,
                                        const Eigen::Matrix3Xd* contacts_walk) {
  if (cfg_.feedback_footholds && contacts_walk != nullptr && !measured_start_) {
    if (contacts_walk->cols() != ik_.num_legs() || !contacts_walk->allFinite())
      throw ModelError("CreepingGait.update: contacts_walk must be 3 x N_c and finite");
    for (int c = 0; c < ik_.num_legs(); ++c) take_measured_foothold(c, contacts_walk);
    measured_start_ = true;
  }
  switch (cmd_.phase) {
    case GaitPhase::Done:
      break;
    case GaitPhase::Stand:
      if (reached(q, -1)) start_step(t);
      break;
    case GaitPhase::Lift:
      if (reached(q, cmd_.leg)) {
        // Swing above the new foothold: yaw and knee final, inner pitch still raised.
        const int leg = cmd_.leg;
        if (terrain_) planned_.col(leg) = plan_[static_cast<size_t>(cmd_.cycle) * ik_.num_legs() + leg];
        else planned_(0, leg) += cfg_.stride;
        foothold_.col(leg) = planned_.col(leg);
        ik_.solve(leg, R_IB_.transpose() * (foothold_.col(leg) - base_), cmd_.q_target);
        cmd_.q_target[ik_.joints(leg).hip_pitch] -= lift_of(leg);
        cmd_.phase = GaitPhase::Swing;
        phase_start_ = t;
      }
      break;
    case GaitPhase::Swing:
      if (reached(q, cmd_.leg)) {
        ik_.solve(cmd_.leg, R_IB_.transpose() * (foothold_.col(cmd_.leg) - base_), cmd_.q_target);
        cmd_.phase = GaitPhase::Lower;
        phase_start_ = t;
        touchdown_since_ = -1.0;
      }
      break;
    case GaitPhase::Lower: {
      // Touchdown: q_d - q < Delta q_c on the inner pitch, steady, for touchdown_hold.
      const int j = ik_.joints(cmd_.leg).hip_pitch;
      const bool touching = cmd_.q_target[j] - q[j] < cfg_.touchdown_threshold && std::abs(qdot[j]) < cfg_.steady_rate;
      if (!touching) {
        touchdown_since_ = -1.0;
      } else if (touchdown_since_ < 0.0) {
        touchdown_since_ = t;
      } else if (t - touchdown_since_ >= cfg_.touchdown_hold) {
        cmd_.stance[cmd_.leg] = true;
        take_measured_foothold(cmd_.leg, contacts_walk);
        set_reference_rotations(cmd_.q_target, cmd_.leg);
        if (cfg_.load_transfer_time > 0.0) {
          cmd_.phase = GaitPhase::Load;
          cmd_.load[cmd_.leg] = 0.0;
          phase_start_ = t;
        } else {
          next_step(t);
        }
      }
      break;
    }
    case GaitPhase::Unload: {
      const double s = (t - phase_start_) / cfg_.load_transfer_time;
      cmd_.load[cmd_.leg] = 1.0 - min_jerk_profile(s);
      if (s >= 1.0) lift(t);
      break;
    }
    case GaitPhase::Load: {
      const double s = (t - phase_start_) / cfg_.load_transfer_time;
      cmd_.load[cmd_.leg] = min_jerk_profile(s);
      if (s >= 1.0) {
        cmd_.load[cmd_.leg] = 1.0;
        next_step(t);
      }
      break;
    }
    case GaitPhase::TorsoShift: {
      const double s = std::clamp((t - phase_start_) / shift_time_, 0.0, 1.0);
      const double blend = 0.5 * (1.0 - std::cos(M_PI * s));
      base_ = shift_from_ + blend * (shift_to_ - shift_from_);
      cmd_.torso_target_W = base_;
      solve_all(base_);
      if (s >= 1.0 && reached(q, -1)) {
        if (cfg_.rolling_feet) {
          // The rolled contact points are the new footholds, at the new reference rotations
          // (data_ holds the model at the targets after set_reference_rotations).
          set_reference_rotations(cmd_.q_target);
          for (int c = 0; c < ik_.num_legs(); ++c) {
            foothold_.col(c) = R_IB_ * (data_.contact_position.col(c) + data_.p_BC) + base_;
            foothold_(2, c) = planned_(2, c);
          }
        }
        next_step(t);
      }
      break;
    }
  }
  return cmd_;
}

}  // namespace spidar
