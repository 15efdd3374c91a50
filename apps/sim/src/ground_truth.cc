#include "spatialchain/sim/ground_truth.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ground_truth_model.h"
#include "spatialchain/formulation/kinematics.h"

namespace spatialchain {

bool GroundTruthOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(cull >= 0.0)) return fail("cull must be >= 0, got " + std::to_string(cull));
  if (!(contact_tolerance > 0.0) || !std::isfinite(contact_tolerance)) {
    return fail("contact_tolerance must be finite and > 0, got " +
                std::to_string(contact_tolerance));
  }
  if (min_samples < 1) return fail("min_samples must be >= 1, got " + std::to_string(min_samples));
  return true;
}

Motion LinearMotion(const ChainConfiguration& a, double t0, const ChainConfiguration& b,
                    double t1) {
  if (!(t1 >= t0)) throw std::invalid_argument("LinearMotion: expected t1 >= t0");
  if (a.q.size() != b.q.size()) throw std::invalid_argument("LinearMotion: joint counts differ");
  Motion m;
  m.t0 = t0;
  m.t1 = t1;
  const double T = t1 - t0;
  m.at = [a, b, t0, T](double t, ChainConfiguration* out) {
    const double s = T > 0 ? std::clamp((t - t0) / T, 0.0, 1.0) : 0.0;
    out->x = a.x + s * (b.x - a.x);
    out->y = a.y + s * (b.y - a.y);
    out->yaw = a.yaw + s * (b.yaw - a.yaw);
    out->q = a.q + s * (b.q - a.q);
  };
  const double inv = T > 0 ? 1.0 / T : 0.0;
  m.base_speed = std::hypot(b.x - a.x, b.y - a.y) * inv;
  m.yaw_rate = std::abs(b.yaw - a.yaw) * inv;
  m.joint_rates = (b.q - a.q).cwiseAbs() * inv;
  return m;
}

namespace {

enum class PairKind { kObstacle, kFloor, kSelf };

// One pair under conservative advancement: measured at `next`, certified until then.
struct PairTask {
  PairKind kind;
  int a, b;      // piece; obstacle index or second piece (-1 for the floor)
  double speed;  // bound on the rate of change of the pair's distance
  double bound;  // lower bound on the distance over the interval (swept bounding spheres)
  double next;
  bool active;
};

}  // namespace

struct GroundTruth::Impl {
  const RobotModel* robot = nullptr;
  GroundTruthOptions options;
  gt::TruthModel model;
  // Scratch (CheckMotion is not thread-safe).
  std::vector<Eigen::Isometry3d> bodies, poses;
  ChainConfiguration config;
  std::vector<double> speeds;
  std::vector<PairTask> tasks;
  std::vector<CollisionPiece> boxes;

  double Speed(std::size_t piece, const Motion& m) const {
    const gt::Levers& l = model.motion[piece];
    return m.base_speed + m.yaw_rate * l.yaw_lever + m.joint_rates.dot(l.levers);
  }
  void Pose(const Motion& m, double t) {
    m.at(t, &config);
    ForwardKinematics(*robot, config, &bodies, nullptr);
    model.Place(bodies, &poses);
  }
  void CacheObstacles(const std::vector<WorldBox>& obstacles);
  void MakeTasks(const Motion& m, const std::vector<WorldBox>& obstacles);
  double Distance(const PairTask& task, const std::vector<WorldBox>& obstacles, double t) const;
  void Record(const PairTask& task, const std::vector<WorldBox>& obstacles, double t,
              ClearanceReport* r) const;
};

void GroundTruth::Impl::CacheObstacles(const std::vector<WorldBox>& obstacles) {
  if (boxes.size() != obstacles.size()) boxes.assign(obstacles.size(), CollisionPiece{});
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (boxes[i].geometry && boxes[i].half == obstacles[i].half_extents) continue;
    boxes[i] = BoxPiece(obstacles[i].half_extents);
  }
}

// Broadphase: bounding spheres swept by the interval's motion bound. Obstacle pairs that stay
// beyond `cull`, and self pairs that cannot meet, are dropped for the whole interval.
void GroundTruth::Impl::MakeTasks(const Motion& m, const std::vector<WorldBox>& obstacles) {
  const double T = m.t1 - m.t0;
  const double tol = options.contact_tolerance;
  tasks.clear();
  const auto& pieces = model.pieces;
  for (std::size_t i = 0; i < pieces.size(); ++i) speeds[i] = Speed(i, m);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const Eigen::Vector3d c = poses[i].translation();
    const int pi = static_cast<int>(i);
    for (std::size_t o = 0; o < obstacles.size(); ++o) {
      const WorldBox& box = obstacles[o];
      const double speed = speeds[i] + box.velocity.norm();
      const double gap = (box.CenterAt(m.t0) - c).norm() - pieces[i].bound_radius -
                         box.half_extents.norm() - speed * T;
      if (gap > options.cull) continue;
      tasks.push_back({PairKind::kObstacle, pi, static_cast<int>(o), speed, gap, m.t0, true});
    }
    if (pieces[i].body > 0) {
      const double gap = c.z() - pieces[i].bound_radius - speeds[i] * T;
      if (gap > tol) continue;
      tasks.push_back({PairKind::kFloor, pi, -1, speeds[i], gap, m.t0, true});
    }
  }
  for (const auto& [a, b] : model.self_pairs) {
    // The base's translation moves both pieces alike.
    const double speed = speeds[a] + speeds[b] - 2.0 * m.base_speed;
    const double gap = (poses[a].translation() - poses[b].translation()).norm() -
                       pieces[a].bound_radius - pieces[b].bound_radius - speed * T;
    if (gap > tol) continue;
    tasks.push_back({PairKind::kSelf, a, b, speed, gap, m.t0, true});
  }
  // Nearest first: a pair whose bound exceeds the clearance measured so far is not measured.
  std::sort(tasks.begin(), tasks.end(),
            [](const PairTask& x, const PairTask& y) { return x.bound < y.bound; });
}

double GroundTruth::Impl::Distance(const PairTask& task, const std::vector<WorldBox>& obstacles,
                                   double t) const {
  const CollisionPiece& p = model.pieces[task.a];
  switch (task.kind) {
    case PairKind::kFloor:
      return p.LowestZ(poses[task.a]);
    case PairKind::kSelf:
      return PieceDistance(p, poses[task.a], model.pieces[task.b], poses[task.b]);
    case PairKind::kObstacle: {
      const WorldBox& box = obstacles[task.b];
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      T.linear() = Eigen::AngleAxisd(box.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
      T.translation() = box.CenterAt(t);
      return PieceDistance(p, poses[task.a], boxes[task.b], T);
    }
  }
  return 0.0;
}

void GroundTruth::Impl::Record(const PairTask& task, const std::vector<WorldBox>& obstacles,
                               double t, ClearanceReport* r) const {
  // Self pairs: name the piece on the later body (the one that moved into the other).
  const bool self = task.kind == PairKind::kSelf;
  const CollisionPiece& p = model.pieces[self ? task.b : task.a];
  Contact c;
  c.kind = task.kind == PairKind::kObstacle ? "obstacle"
           : task.kind == PairKind::kFloor  ? "floor"
                                            : "self";
  c.link = model.links[p.link];
  c.body = model.link_body[p.link];
  c.other = task.kind == PairKind::kObstacle ? obstacles[task.b].label
            : task.kind == PairKind::kFloor  ? std::string("floor")
                                             : model.links[model.pieces[task.a].link];
  c.time = t;
  for (const Contact& k : r->contacts) {
    if (k.link == c.link && k.other == c.other && k.kind == c.kind) return;  // another piece
  }
  r->contacts.push_back(std::move(c));
}

GroundTruth::GroundTruth(const RobotModel& robot, const GroundTruthOptions& options)
    : impl_(std::make_unique<Impl>()) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ground truth: " + why);
  impl_->robot = &robot;
  impl_->options = options;
  const std::string xml = options.urdf_xml.empty() ? ReadUrdfText(robot) : options.urdf_xml;
  impl_->model = gt::BuildTruthModel(robot, xml, options.contact_tolerance);
  impl_->poses.resize(impl_->model.pieces.size());
  impl_->speeds.resize(impl_->model.pieces.size());
}

GroundTruth::~GroundTruth() = default;
GroundTruth::GroundTruth(GroundTruth&&) noexcept = default;
GroundTruth& GroundTruth::operator=(GroundTruth&&) noexcept = default;

const std::vector<std::pair<std::string, std::string>>& GroundTruth::allowed_pairs() const {
  return impl_->model.allowed;
}
const std::vector<std::string>& GroundTruth::warnings() const { return impl_->model.warnings; }

double GroundTruth::SpeedBound(const std::string& link, const Motion& motion) const {
  double s = 0.0;
  bool found = false;
  const auto& pieces = impl_->model.pieces;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    if (impl_->model.links[pieces[i].link] != link) continue;
    s = std::max(s, impl_->Speed(i, motion));
    found = true;
  }
  if (!found) throw std::invalid_argument("SpeedBound: no checked link named '" + link + "'");
  return s;
}

ClearanceReport GroundTruth::Check(const ChainConfiguration& config,
                                   const std::vector<WorldBox>& obstacles, double time) const {
  Motion m;
  m.t0 = m.t1 = time;
  m.at = [&config](double, ChainConfiguration* out) { *out = config; };
  m.joint_rates = Eigen::VectorXd::Zero(impl_->robot->num_joints());
  return CheckMotion(m, obstacles);
}

ClearanceReport GroundTruth::CheckMotion(const Motion& motion,
                                         const std::vector<WorldBox>& obstacles) const {
  Impl& s = *impl_;
  if (!motion.at) throw std::invalid_argument("CheckMotion: the motion has no config(t)");
  if (!(motion.t1 >= motion.t0) || motion.joint_rates.size() != s.robot->num_joints() ||
      !(motion.base_speed >= 0) || !(motion.yaw_rate >= 0) ||
      !(motion.joint_rates.array() >= 0).all() || !std::isfinite(motion.base_speed) ||
      !std::isfinite(motion.yaw_rate) || !motion.joint_rates.allFinite()) {
    throw std::invalid_argument("CheckMotion: expected t1 >= t0 and finite rates >= 0 for " +
                                std::to_string(s.robot->num_joints()) + " joints");
  }
  s.CacheObstacles(obstacles);
  s.Pose(motion, motion.t0);
  s.MakeTasks(motion, obstacles);
  const double t0 = motion.t0, t1 = motion.t1, tol = s.options.contact_tolerance;
  const double grid = (t1 - t0) / s.options.min_samples;
  ClearanceReport r;
  double closest = std::numeric_limits<double>::infinity();
  double posed = t0;
  while (true) {
    double t = std::numeric_limits<double>::infinity();
    for (const PairTask& k : s.tasks) {
      if (k.active) t = std::min(t, k.next);
    }
    if (!(t <= t1)) break;
    if (t != posed) s.Pose(motion, t);
    posed = t;
    ++r.intervals;
    for (PairTask& k : s.tasks) {
      if (!k.active || k.next > t) continue;
      // Cannot touch, cannot lower the clearance: certified without a measurement.
      if (t == t0 && k.bound > std::max(tol, k.kind == PairKind::kObstacle ? closest : 0.0)) {
        k.active = false;
        continue;
      }
      const double d = s.Distance(k, obstacles, t);
      if (k.kind == PairKind::kObstacle && d < closest) {
        closest = d;
        r.body = s.model.link_body[s.model.pieces[k.a].link];
        r.link = s.model.links[s.model.pieces[k.a].link];
        r.obstacle = obstacles[k.b].label;
      }
      if (d <= tol) {
        s.Record(k, obstacles, t, &r);
        k.active = false;
        continue;
      }
      // Certified: the distance stays above tol / 2 until `next`.
      double next =
          k.speed > 0 ? t + (d - 0.5 * tol) / k.speed : std::numeric_limits<double>::infinity();
      // A pair that needs more samples gets at least the uniform ones (min_samples).
      if (next <= t1 && grid > 0) {
        next = std::min(next, t0 + grid * (std::floor((t - t0) / grid + 1e-9) + 1.0));
      }
      if (next > t1) {
        k.active = false;
      } else {
        k.next = std::max(next, std::nextafter(t, t1 + 1.0));
      }
    }
  }
  r.min_clearance = std::max(0.0, closest);
  if (!r.contacts.empty()) {
    std::stable_sort(r.contacts.begin(), r.contacts.end(),
                     [](const Contact& a, const Contact& b) { return a.time < b.time; });
    const Contact& first = r.contacts.front();
    r.contact = true;
    r.min_clearance = 0.0;
    r.kind = first.kind;
    r.body = first.body;
    r.link = first.link;
    r.obstacle = first.other;
    r.time = first.time;
  }
  return r;
}

}  // namespace spatialchain
