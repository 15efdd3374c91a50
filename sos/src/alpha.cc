#include "spatialchain/sos/alpha.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "spatialchain/sos/support.h"

namespace spatialchain {

bool AlphaOptions::IsValid(std::string* why) const {
  if (method == AlphaMethod::kSos) return sos.IsValid(why);
  return true;
}

AlphaOptions ParseAlphaMethod(const std::string& name, const AlphaOptions& base) {
  AlphaOptions o = base;
  if (name == "closed") {
    o.method = AlphaMethod::kClosedForm;
  } else if (name == "sos-csdp" || name == "sos-dsdp") {
    o.method = AlphaMethod::kSos;
    o.sos.backend = name.substr(4);
  } else {
    throw std::invalid_argument("alpha method: expected closed, sos-csdp or sos-dsdp, got \"" +
                                name + "\"");
  }
  return o;
}

std::string AlphaMethodName(const AlphaOptions& options) {
  return options.method == AlphaMethod::kClosedForm ? "closed" : "sos-" + options.sos.backend;
}

const char* AlphaStatusName(AlphaStatus s) {
  switch (s) {
    case AlphaStatus::kOk:
      return "ok";
    case AlphaStatus::kReducedAccuracy:
      return "reduced_accuracy";
    case AlphaStatus::kSdpFailed:
      return "sdp_failed";
  }
  return "?";
}

void PoseToRotationTranslation(const ConstVectorRef& pose, Eigen::Matrix3d* R, Eigen::Vector3d* p) {
  *p = pose.head<3>();
  *R = Eigen::Quaterniond(pose[6], pose[3], pose[4], pose[5]).normalized().toRotationMatrix();
}

AlphaModel::AlphaModel(std::vector<PlacedShape> shapes, AlphaOptions options)
    : shapes_(std::move(shapes)), options_(std::move(options)) {
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument(why);
  if (shapes_.empty())
    throw std::invalid_argument("AlphaModel: expected at least one shape, got 0");
  for (std::size_t s = 0; s < shapes_.size(); ++s) {
    const Shape& shape = shapes_[s].shape;
    const std::string name =
        "AlphaModel: shape " + std::to_string(s) + " (" + ShapeKindName(shape.kind()) + ")";
    if (!shapes_[s].origin.matrix().allFinite()) {
      throw std::invalid_argument(name + ": expected a finite origin");
    }
    const Eigen::AlignedBox3d bb = shape.BoundingBox();
    PlacedShape box = shapes_[s];
    box.shape = Shape::Box(0.5 * (bb.max() - bb.min()));
    box.origin = shapes_[s].origin * Eigen::Translation3d(bb.center());
    boxes_.push_back(box);
    if (options_.method == AlphaMethod::kClosedForm) {
      if (!shape.IsConvex()) {
        throw std::invalid_argument(name +
                                    ": the closed form needs a convex shape with a support "
                                    "function; use the SOS method for polynomial sets");
      }
      programs_.push_back(nullptr);
      continue;
    }
    if (shape.polynomial_inequalities().empty()) {
      throw std::invalid_argument(name +
                                  ": expected a polynomial description for the SOS method, "
                                  "got none (use the closed form)");
    }
    std::vector<Polynomial> f;
    for (const auto& terms : shape.polynomial_inequalities())
      f.push_back(Polynomial::FromTerms(terms));
    programs_.push_back(std::make_shared<const PutinarProgram>(std::move(f), bb, options_.sos));
  }
}

namespace {

// The per-face loop shared by the exact and the bounding-box closed forms (no allocation).
AlphaResult ClosedForm(const std::vector<PlacedShape>& shapes, const ConvexRegion& region,
                       const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  AlphaResult out;
  out.alpha = -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = p - region.center;
  for (int j = 0; j < region.num_faces(); ++j) {
    const Eigen::Vector3d f = region.A.row(j).transpose();
    const double gj = region.g(j);
    const Eigen::Vector3d u = R.transpose() * f;  // face normal in the body frame
    const double fd = f.dot(d);
    for (std::size_t s = 0; s < shapes.size(); ++s) {
      Eigen::Vector3d x;
      const double a = (fd + PlacedSupport(shapes[s], u, &x)) / gj;
      if (a > out.alpha) {
        out.alpha = a;
        out.active_face = j;
        out.active_shape = static_cast<int>(s);
        out.argmax_body = x;
      }
    }
  }
  const int j = out.active_face;
  const double gj = region.g(j);
  const Eigen::Vector3d f = region.A.row(j).transpose();
  out.gradient.head<3>() = f / gj;
  out.gradient.tail<3>() = out.argmax_body.cross(R.transpose() * f) / gj;
  return out;
}

}  // namespace

AlphaResult AlphaModel::Evaluate(const ConvexRegion& region, const Eigen::Matrix3d& R,
                                 const Eigen::Vector3d& p) const {
  if (options_.method == AlphaMethod::kClosedForm) return ClosedForm(shapes_, region, R, p);

  AlphaResult out;
  out.alpha = -std::numeric_limits<double>::infinity();
  for (int j = 0; j < region.num_faces(); ++j) {
    const Eigen::Vector3d f = region.A.row(j).transpose();
    const double gj = region.g(j);
    const Polynomial face = Polynomial::Linear(f, -f.dot(region.center));  // F_j (y − c)
    for (int s = 0; s < num_shapes(); ++s) {
      const Eigen::Matrix3d Ro = shapes_[s].origin.linear();
      const Eigen::Vector3d po = shapes_[s].origin.translation();
      // t − F_j (R x_b + p − c) with x_b = R_o x + p_o, x in the shape frame.
      const Polynomial target = face.Substitute(R * Ro, R * po + p);
      const PutinarProgram::Bound b = programs_[s]->UpperBound(target);
      if (!SdpSucceeded(b.status)) {
        out.status = AlphaStatus::kSdpFailed;
        out.alpha = std::numeric_limits<double>::quiet_NaN();
        out.active_face = j;
        out.active_shape = s;
        out.gradient.setConstant(std::numeric_limits<double>::quiet_NaN());
        out.message = "face " + std::to_string(j) + ", shape " + std::to_string(s) + ": SDP " +
                      SdpStatusName(b.status) + " (" + b.message + ")";
        return out;
      }
      if (b.status == SdpStatus::kReducedAccuracy) out.status = AlphaStatus::kReducedAccuracy;
      const double a = b.value / gj;
      if (a > out.alpha) {
        out.alpha = a;
        out.active_face = j;
        out.active_shape = s;
        out.argmax_body = Ro * b.argmax + po;
      }
    }
  }
  const int j = out.active_face;
  const double gj = region.g(j);
  const Eigen::Vector3d f = region.A.row(j).transpose();
  out.gradient.head<3>() = f / gj;
  out.gradient.tail<3>() = out.argmax_body.cross(R.transpose() * f) / gj;
  return out;
}

AlphaResult AlphaModel::Evaluate(const ConvexRegion& region, const ConstVectorRef& pose) const {
  if (pose.size() != 7) {
    throw std::invalid_argument("AlphaModel::Evaluate: expected 7 pose coordinates, got " +
                                std::to_string(pose.size()));
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  PoseToRotationTranslation(pose, &R, &p);
  return Evaluate(region, R, p);
}

AlphaResult AlphaModel::EvaluateBoundingBoxes(const ConvexRegion& region, const Eigen::Matrix3d& R,
                                              const Eigen::Vector3d& p) const {
  return ClosedForm(boxes_, region, R, p);
}

SupportResult AlphaModel::Support(int shape, const Eigen::Vector3d& u_body) const {
  if (shape < 0 || shape >= num_shapes()) {
    throw std::invalid_argument("AlphaModel::Support: expected shape index in [0, " +
                                std::to_string(num_shapes()) + "), got " + std::to_string(shape));
  }
  SupportResult out;
  const PlacedShape& ps = shapes_[shape];
  if (options_.method == AlphaMethod::kClosedForm) {
    out.value = PlacedSupport(ps, u_body, &out.argmax_body);
    return out;
  }
  const Eigen::Matrix3d Ro = ps.origin.linear();
  const Eigen::Vector3d po = ps.origin.translation();
  const PutinarProgram::Bound b =
      programs_[shape]->UpperBound(Polynomial::Linear(Ro.transpose() * u_body, u_body.dot(po)));
  if (!SdpSucceeded(b.status)) {
    out.status = AlphaStatus::kSdpFailed;
    out.value = std::numeric_limits<double>::quiet_NaN();
    out.message = std::string("SDP ") + SdpStatusName(b.status) + " (" + b.message + ")";
    return out;
  }
  if (b.status == SdpStatus::kReducedAccuracy) out.status = AlphaStatus::kReducedAccuracy;
  out.value = b.value;
  out.argmax_body = Ro * b.argmax + po;
  return out;
}

}  // namespace spatialchain
