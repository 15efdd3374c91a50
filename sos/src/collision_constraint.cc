#include "spatialchain/sos/collision_constraint.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "spatialchain/sos/support.h"

namespace spatialchain {

CollisionForm ParseCollisionForm(const std::string& name) {
  if (name == "alpha") return CollisionForm::kAlpha;
  if (name == "faces") return CollisionForm::kFaces;
  if (name == "vertices") return CollisionForm::kVertices;
  throw std::invalid_argument("collision form: expected alpha, faces or vertices, got \"" + name +
                              "\"");
}

const char* CollisionFormName(CollisionForm form) {
  switch (form) {
    case CollisionForm::kAlpha:
      return "alpha";
    case CollisionForm::kFaces:
      return "faces";
    case CollisionForm::kVertices:
      return "vertices";
  }
  return "?";
}

bool CollisionConstraintOptions::IsValid(std::string* why) const {
  if (!(margin >= 0.0 && margin < 1.0)) {
    if (why) *why = "collision margin: expected a value in [0, 1), got " + std::to_string(margin);
    return false;
  }
  if (!(smoothing >= 0.0) || !std::isfinite(smoothing)) {
    if (why) *why = "collision smoothing: expected >= 0, got " + std::to_string(smoothing);
    return false;
  }
  if (face_capacity < 0) {
    if (why) *why = "collision face capacity: expected >= 0, got " + std::to_string(face_capacity);
    return false;
  }
  return true;
}

CollisionData::CollisionData(int nc, int ndx, int nu)
    : ConstraintData(nc, ndx, nu), rows_grad(Eigen::MatrixXd::Zero(nc, 6)) {}

namespace {

// Empty → zeros; else checks the size and the sign.
Eigen::VectorXd CheckRelaxation(Eigen::VectorXd r, int nc, const char* who) {
  if (r.size() == 0) return Eigen::VectorXd::Zero(nc);
  if (r.size() != nc) {
    throw std::invalid_argument(std::string(who) + ": relaxation: expected " + std::to_string(nc) +
                                " values (one per row), got " + std::to_string(r.size()));
  }
  if (!r.allFinite() || (r.array() < 0.0).any()) {
    throw std::invalid_argument(std::string(who) + ": relaxation: expected finite values >= 0");
  }
  return r;
}

// Checks an in-place relaxation: nc values, finite, ≥ 0.
void CheckRelaxationValues(const Eigen::Ref<const Eigen::VectorXd>& r, int nc, const char* who) {
  if (r.size() != nc) {
    throw std::invalid_argument(std::string(who) + ": relaxation: expected " + std::to_string(nc) +
                                " values (one per row), got " + std::to_string(r.size()));
  }
  if (!r.allFinite() || (r.array() < 0.0).any()) {
    throw std::invalid_argument(std::string(who) + ": relaxation: expected finite values >= 0");
  }
}

// Face slots of the faces forms: the capacity asked for, at least the region's faces.
int FaceSlots(const ConvexRegion& region, const CollisionConstraintOptions& options) {
  return std::max(static_cast<int>(region.A.rows()), options.face_capacity);
}

// Rows of the faces / vertices forms for a model and nf face slots.
int CountFaceRows(const std::shared_ptr<const AlphaModel>& model, int nf, bool split) {
  int rows = 0;
  Eigen::Matrix3Xd points;
  double radius = 0.0;
  for (const PlacedShape& s : model->shapes()) {
    rows +=
        nf * (split && s.shape.Generators(&points, &radius) ? static_cast<int>(points.cols()) : 1);
  }
  return rows;
}

void ValidateRegion(const ConvexRegion& region, const char* who) {
  std::string why;
  if (!region.IsValid(&why)) throw std::invalid_argument(std::string(who) + ": " + why);
}

std::shared_ptr<const AlphaModel> RequireModel(std::shared_ptr<const AlphaModel> m,
                                               const char* who) {
  if (!m) throw std::invalid_argument(std::string(who) + ": expected an AlphaModel, got null");
  return m;
}

void Pose(const ConstVectorRef& x, Eigen::Matrix3d* R, Eigen::Vector3d* p) {
  PoseToRotationTranslation(x, R, p);
}

// The data holds an evaluation at x of the model's present region and relaxation.
bool SameX(const CollisionData& d, const ConstVectorRef& x, long revision) {
  return d.has_calc && d.revision_calc == revision && (d.x_calc - x).cwiseAbs().maxCoeff() == 0.0;
}

void ValidateRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                    const Eigen::Ref<const Eigen::VectorXd>& b, const Eigen::Vector3d& center,
                    const char* who) {
  std::string why;
  if (!IsValidRegion(A, b, center, &why))
    throw std::invalid_argument(std::string(who) + ": " + why);
}

}  // namespace

// ------------------------------------------------------------------------------- alpha form
AlphaCollisionConstraint::AlphaCollisionConstraint(std::shared_ptr<const AlphaModel> model,
                                                   ConvexRegion region, int nu, double margin,
                                                   Eigen::VectorXd relaxation)
    : CollisionConstraint(PoseSpaceInstance(), 1, nu),
      model_(RequireModel(std::move(model), "AlphaCollisionConstraint")),
      region_(std::move(region)),
      margin_(margin),
      relaxation_(CheckRelaxation(std::move(relaxation), 1, "AlphaCollisionConstraint")) {
  ValidateRegion(region_, "AlphaCollisionConstraint");
  CollisionConstraintOptions o;
  o.margin = margin;
  std::string why;
  if (!o.IsValid(&why)) throw std::invalid_argument("AlphaCollisionConstraint: " + why);
}

std::unique_ptr<ConstraintData> AlphaCollisionConstraint::CreateData() const {
  return std::make_unique<CollisionData>(nc(), state().ndx(), nu());
}

void AlphaCollisionConstraint::Calc(ConstraintData* data_base, const ConstVectorRef& x,
                                    const ConstVectorRef&) const {
  auto* data = static_cast<CollisionData*>(data_base);
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  Pose(x, &R, &p);
  data->last = model_->Evaluate(region_, R, p);
  data->used_fallback = false;
  if (data->last.status == AlphaStatus::kSdpFailed) {
    data->last = model_->EvaluateBoundingBoxes(region_, R, p);
    data->used_fallback = true;
    ++data->sdp_failures;
  }
  data->c[0] = data->last.alpha - (1.0 - margin_) - relaxation_[0];
  data->x_calc = x;
  data->has_calc = true;
  data->revision_calc = revision_;
}

void AlphaCollisionConstraint::CalcDiff(ConstraintData* data_base, const ConstVectorRef& x,
                                        const ConstVectorRef& u) const {
  auto* data = static_cast<CollisionData*>(data_base);
  if (model_->options().method == AlphaMethod::kClosedForm) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    Pose(x, &R, &p);
    data->last = model_->Evaluate(region_, R, p);
  } else if (!SameX(*data, x, revision_)) {
    Calc(data, x, u);
  }
  data->Cx.row(0) = data->last.gradient.transpose();
  data->Cu.setZero();
}

bool AlphaCollisionConstraint::SetRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                                         const Eigen::Ref<const Eigen::VectorXd>& b,
                                         const Eigen::Vector3d& center) {
  ValidateRegion(A, b, center, "AlphaCollisionConstraint");
  region_.A = A;
  region_.b = b;
  region_.center = center;
  ++revision_;
  return true;
}

std::shared_ptr<CollisionConstraint> AlphaCollisionConstraint::Unpadded() const {
  return std::make_shared<AlphaCollisionConstraint>(model_, region_, nu(), margin_, relaxation_);
}

void AlphaCollisionConstraint::SetRelaxation(const Eigen::Ref<const Eigen::VectorXd>& r) {
  CheckRelaxationValues(r, nc(), "AlphaCollisionConstraint");
  relaxation_ = r;
  ++revision_;
}

// ------------------------------------------------------------------------------- faces form
FacesCollisionConstraint::FacesCollisionConstraint(std::shared_ptr<const AlphaModel> model,
                                                   ConvexRegion region, int nu,
                                                   const CollisionConstraintOptions& options,
                                                   Eigen::VectorXd relaxation)
    : CollisionConstraint(
          PoseSpaceInstance(),
          CountFaceRows(RequireModel(model, "FacesCollisionConstraint"), FaceSlots(region, options),
                        options.form == CollisionForm::kVertices),
          nu),
      model_(std::move(model)),
      options_(options),
      split_(options.form == CollisionForm::kVertices),
      relaxation_(CheckRelaxation(std::move(relaxation), nc(), "FacesCollisionConstraint")) {
  const int slots = FaceSlots(region, options_);
  options_.face_capacity = slots;  // a copy made from options() has the same rows
  int first = 0;
  for (const PlacedShape& placed : model_->shapes()) {
    ShapeRows rows;
    Eigen::Matrix3Xd points;
    if (split_ && placed.shape.Generators(&points, &rows.radius)) {
      rows.split = true;
      rows.points = placed.origin * points;  // into the body frame
      rows.per_face = static_cast<int>(rows.points.cols());
    }
    rows.first = first;
    first += slots * rows.per_face;
    layout_.push_back(std::move(rows));
  }
  A_ = Eigen::MatrixX3d::Zero(slots, 3);
  b_ = g_ = face_norm_ = face_scale_ = Eigen::VectorXd::Zero(slots);
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("FacesCollisionConstraint: " + why);
  if (options_.smoothing > 0.0 && model_->options().method != AlphaMethod::kClosedForm) {
    throw std::invalid_argument(
        "FacesCollisionConstraint: smoothing applies to the closed form only, got method " +
        AlphaMethodName(model_->options()));
  }
  SetRegion(region.A, region.b, region.center);
  revision_ = 0;
}

bool FacesCollisionConstraint::SetRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                                         const Eigen::Ref<const Eigen::VectorXd>& b,
                                         const Eigen::Vector3d& center) {
  ValidateRegion(A, b, center, "FacesCollisionConstraint");
  const int nf = static_cast<int>(A.rows());
  if (nf > face_capacity()) return false;
  nf_ = nf;
  A_.topRows(nf) = A;
  b_.head(nf) = b;
  center_ = center;
  // Per face, once: the rows need its norm (the ball of a split shape) and the row scale.
  for (int j = 0; j < nf; ++j) {
    g_[j] = b[j] - A.row(j).dot(center);
    face_norm_[j] = A.row(j).norm();
    face_scale_[j] = options_.normalize_faces ? 1.0 / face_norm_[j] : 1.0;
  }
  ++revision_;
  return true;
}

void FacesCollisionConstraint::SetRelaxation(const Eigen::Ref<const Eigen::VectorXd>& r) {
  CheckRelaxationValues(r, nc(), "FacesCollisionConstraint");
  relaxation_ = r;
  ++revision_;
}

ConvexRegion FacesCollisionConstraint::region() const {
  return ConvexRegion{A_.topRows(nf_), b_.head(nf_), center_};
}

bool FacesCollisionConstraint::RowActive(int row) const {
  for (auto s = layout_.rbegin(); s != layout_.rend(); ++s) {
    if (row >= s->first) return (row - s->first) / s->per_face < nf_;
  }
  return false;
}

std::shared_ptr<CollisionConstraint> FacesCollisionConstraint::Unpadded() const {
  CollisionConstraintOptions o = options_;
  o.face_capacity = 0;
  int active = 0;
  for (int i = 0; i < nc(); ++i) active += RowActive(i);
  Eigen::VectorXd relaxation(active);
  for (int i = 0, j = 0; i < nc(); ++i) {
    if (RowActive(i)) relaxation[j++] = relaxation_[i];
  }
  return std::make_shared<FacesCollisionConstraint>(model_, region(), nu(), o, relaxation);
}

std::unique_ptr<ConstraintData> FacesCollisionConstraint::CreateData() const {
  return std::make_unique<CollisionData>(nc(), state().ndx(), nu());
}

bool FacesCollisionConstraint::Rows(const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                                    Eigen::Ref<Eigen::VectorXd> c, Eigen::MatrixXd* grad,
                                    bool boxes) const {
  const bool closed = boxes || model_->options().method == AlphaMethod::kClosedForm;
  const std::vector<PlacedShape>& shapes = boxes ? model_->bounding_boxes() : model_->shapes();
  const Eigen::Vector3d d = p - center_;
  const double keep = 1.0 - options_.margin;
  const int slots = face_capacity();
  for (int s = 0; s < model_->num_shapes(); ++s) {
    const ShapeRows& layout = layout_[static_cast<std::size_t>(s)];
    int row = layout.first;
    for (int j = 0; j < nf_; ++j) {
      const Eigen::Vector3d f = A_.row(j).transpose();
      const double scale = face_scale_[j];
      const Eigen::Vector3d u = R.transpose() * f;
      const double base = f.dot(d) - keep * g_[j];
      if (layout.split) {
        // Exact and smooth: no SDP, no smoothing needed. ‖u‖ = ‖f‖ (R is a rotation).
        const double ball = layout.radius * face_norm_[j];
        for (int i = 0; i < layout.points.cols(); ++i, ++row) {
          c[row] = (base + u.dot(layout.points.col(i)) + ball) * scale - relaxation_[row];
          if (grad) {
            // x = g_i + r u/‖u‖; the ball part has no rotational gradient (x_ball ∥ u).
            grad->block<1, 3>(row, 0) = scale * f.transpose();
            grad->block<1, 3>(row, 3) = scale * layout.points.col(i).cross(u).transpose();
          }
        }
        continue;
      }
      double h = 0.0;
      Eigen::Vector3d x;
      if (closed) {
        h = options_.smoothing > 0.0 && !boxes
                ? PlacedSmoothSupport(shapes[s], u, options_.smoothing, &x)
                : PlacedSupport(shapes[s], u, &x);
      } else {
        const SupportResult r = model_->Support(s, u);
        if (r.status == AlphaStatus::kSdpFailed) return false;
        h = r.value;
        x = r.argmax_body;
      }
      c[row] = (base + h) * scale - relaxation_[row];
      if (grad) {
        grad->block<1, 3>(row, 0) = scale * f.transpose();
        grad->block<1, 3>(row, 3) = scale * x.cross(u).transpose();
      }
      ++row;
    }
    // The unused face slots: neutral rows.
    const int unused = (slots - nf_) * layout.per_face;
    c.segment(row, unused).setConstant(kNeutralRow);
    if (grad) grad->middleRows(row, unused).setZero();
  }
  return true;
}

void FacesCollisionConstraint::Calc(ConstraintData* data_base, const ConstVectorRef& x,
                                    const ConstVectorRef&) const {
  auto* data = static_cast<CollisionData*>(data_base);
  Eigen::Matrix3d R;
  Eigen::Vector3d p;
  Pose(x, &R, &p);
  data->used_fallback = false;
  // The gradients come with the rows (a cross product per row beside the support evaluation),
  // so that CalcDiff at the same pose, the solvers' usual order, only copies them.
  if (!Rows(R, p, data->c, &data->rows_grad, false)) {
    Rows(R, p, data->c, &data->rows_grad, true);
    data->used_fallback = true;
    ++data->sdp_failures;
  }
  data->x_calc = x;
  data->has_calc = true;
  data->revision_calc = revision_;
}

void FacesCollisionConstraint::CalcDiff(ConstraintData* data_base, const ConstVectorRef& x,
                                        const ConstVectorRef& u) const {
  auto* data = static_cast<CollisionData*>(data_base);
  if (!SameX(*data, x, revision_)) Calc(data, x, u);
  data->Cx = data->rows_grad;
  data->Cu.setZero();
}

std::shared_ptr<CollisionConstraint> MakeCollisionConstraint(
    std::shared_ptr<const AlphaModel> model, ConvexRegion region, int nu,
    const CollisionConstraintOptions& options, Eigen::VectorXd relaxation) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("MakeCollisionConstraint: " + why);
  if (options.form == CollisionForm::kAlpha) {
    if (options.smoothing > 0.0) {
      throw std::invalid_argument(
          "MakeCollisionConstraint: smoothing applies to the faces form only");
    }
    return std::make_shared<AlphaCollisionConstraint>(std::move(model), std::move(region), nu,
                                                      options.margin, std::move(relaxation));
  }
  return std::make_shared<FacesCollisionConstraint>(std::move(model), std::move(region), nu,
                                                    options, std::move(relaxation));
}

}  // namespace spatialchain
