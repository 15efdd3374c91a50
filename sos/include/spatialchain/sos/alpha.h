// The scaling factor α of a link in its free region and its gradient (SPEC §3).
//
// α = the smallest scaling of the region about its centre c that contains the link:
//   α = max_j t_j / g_j,  t_j = max_{x ∈ W} F_j (R x + p − c),
// with (R, p) the link body frame's world pose and W the link's shapes in its body frame. For
// a link with several shapes α is the maximum over them (the union must fit). Closed form:
// t_j = F_j (p − c) + h_W(Rᵀ F_jᵀ) with the support function h_W. SOS: t_j is the Putinar bound
// of F_j (R x + p − c) over W (putinar.h), exact for the convex kinds that have a polynomial
// description, an upper bound (safe) for general polynomial sets.
//
// Gradient in the pose tangent space [dp (world); dθ (body, right perturbation R Exp(dθ))], by
// the envelope theorem at the active face j* and its maximiser x* (body frame):
//   ∂α/∂p = F_j*ᵀ / g_j*,   ∂α/∂θ = x* × (Rᵀ F_j*ᵀ) / g_j*.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/formulation/shape.h"
#include "spatialchain/ocp/state_space.h"
#include "spatialchain/sos/putinar.h"
#include "spatialchain/sos/region.h"

namespace spatialchain {

enum class AlphaMethod { kClosedForm, kSos };

struct AlphaOptions {
  AlphaMethod method = AlphaMethod::kClosedForm;
  SosOptions sos;  // used by kSos
  bool IsValid(std::string* why) const;
};

// "closed" | "sos-csdp" | "sos-dsdp" (sets method and sos.backend on top of `base`); throws
// std::invalid_argument for anything else.
AlphaOptions ParseAlphaMethod(const std::string& name, const AlphaOptions& base = {});
std::string AlphaMethodName(const AlphaOptions& options);

enum class AlphaStatus {
  kOk,
  kReducedAccuracy,  // an SDP converged only to reduced accuracy (value still an estimate)
  kSdpFailed,        // an SDP failed: alpha is NaN, message says why
};
const char* AlphaStatusName(AlphaStatus s);

struct AlphaResult {
  AlphaStatus status = AlphaStatus::kOk;
  double alpha = 0.0;
  int active_face = -1;
  int active_shape = -1;
  Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Vector3d argmax_body = Eigen::Vector3d::Zero();  // x* of the active (shape, face)
  std::string message;                                    // set on SDP trouble only
};

struct SupportResult {
  AlphaStatus status = AlphaStatus::kOk;
  double value = 0.0;                                     // h(u) (or its SOS bound)
  Eigen::Vector3d argmax_body = Eigen::Vector3d::Zero();  // maximiser = ∇h(u)
  std::string message;
};

// The link's shapes and how α is computed; immutable, shareable across regions and threads.
// Construction builds the SOS programs once (per shape).
class AlphaModel {
 public:
  // Throws std::invalid_argument for no shapes, invalid options, a non-convex shape with the
  // closed form, or a shape without polynomial description (capsule) with SOS.
  AlphaModel(std::vector<PlacedShape> shapes, AlphaOptions options);

  const std::vector<PlacedShape>& shapes() const { return shapes_; }
  int num_shapes() const { return static_cast<int>(shapes_.size()); }
  const AlphaOptions& options() const { return options_; }
  // Each shape's axis-aligned bounding box (shape frame) as a box placed like the shape.
  const std::vector<PlacedShape>& bounding_boxes() const { return boxes_; }

  // α at the body pose (R, p). Closed form: no allocation. The region must be valid (the
  // constraint models validate it once; this function does not).
  AlphaResult Evaluate(const ConvexRegion& region, const Eigen::Matrix3d& R,
                       const Eigen::Vector3d& p) const;
  // Pose coordinates [px py pz qx qy qz qw].
  AlphaResult Evaluate(const ConvexRegion& region, const ConstVectorRef& pose) const;
  // α of the shapes' bounding boxes (closed form): an upper bound of the true α, the
  // conservative fallback of the constraints when an SDP fails.
  AlphaResult EvaluateBoundingBoxes(const ConvexRegion& region, const Eigen::Matrix3d& R,
                                    const Eigen::Vector3d& p) const;

  // max_{x ∈ W_s} u·x (body frame) by the model's method.
  SupportResult Support(int shape, const Eigen::Vector3d& u_body) const;

  // The SOS program of shape s (null for the closed form).
  const PutinarProgram* program(int shape) const { return programs_[shape].get(); }

 private:
  std::vector<PlacedShape> shapes_;
  std::vector<PlacedShape> boxes_;  // bounding boxes, same origins
  AlphaOptions options_;
  std::vector<std::shared_ptr<const PutinarProgram>> programs_;
};

// Rotation and position of pose coordinates [px py pz qx qy qz qw] (quaternion normalised).
void PoseToRotationTranslation(const ConstVectorRef& pose, Eigen::Matrix3d* R, Eigen::Vector3d* p);

}  // namespace spatialchain
