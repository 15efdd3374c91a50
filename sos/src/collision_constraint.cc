#include "spatialchain/sos/collision_constraint.h"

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

// Rows of the faces / vertices forms for a model and a region of nf faces.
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

bool SameX(const CollisionData& d, const ConstVectorRef& x) {
  return d.has_calc && (d.x_calc - x).cwiseAbs().maxCoeff() == 0.0;
}

}  // namespace

// ------------------------------------------------------------------------------- alpha form
AlphaCollisionConstraint::AlphaCollisionConstraint(std::shared_ptr<const AlphaModel> model,
                                                   ConvexRegion region, int nu, double margin,
                                                   Eigen::VectorXd relaxation)
    : ConstraintModel(PoseSpaceInstance(), 1, nu),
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
}

void AlphaCollisionConstraint::CalcDiff(ConstraintData* data_base, const ConstVectorRef& x,
                                        const ConstVectorRef& u) const {
  auto* data = static_cast<CollisionData*>(data_base);
  if (model_->options().method == AlphaMethod::kClosedForm) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    Pose(x, &R, &p);
    data->last = model_->Evaluate(region_, R, p);
  } else if (!SameX(*data, x)) {
    Calc(data, x, u);
  }
  data->Cx.row(0) = data->last.gradient.transpose();
  data->Cu.setZero();
}

// ------------------------------------------------------------------------------- faces form
FacesCollisionConstraint::FacesCollisionConstraint(std::shared_ptr<const AlphaModel> model,
                                                   ConvexRegion region, int nu,
                                                   const CollisionConstraintOptions& options,
                                                   Eigen::VectorXd relaxation)
    : ConstraintModel(PoseSpaceInstance(),
                      CountFaceRows(RequireModel(model, "FacesCollisionConstraint"),
                                    static_cast<int>(region.A.rows()),
                                    options.form == CollisionForm::kVertices),
                      nu),
      model_(std::move(model)),
      region_(std::move(region)),
      options_(options),
      split_(options.form == CollisionForm::kVertices),
      relaxation_(CheckRelaxation(std::move(relaxation), nc(), "FacesCollisionConstraint")) {
  for (const PlacedShape& placed : model_->shapes()) {
    ShapeRows rows;
    Eigen::Matrix3Xd points;
    if (split_ && placed.shape.Generators(&points, &rows.radius)) {
      rows.split = true;
      rows.points = placed.origin * points;  // into the body frame
    }
    layout_.push_back(std::move(rows));
  }
  ValidateRegion(region_, "FacesCollisionConstraint");
  // Per face, once: the rows need its norm (the ball of a split shape) and the row scale.
  face_norm_ = region_.A.rowwise().norm();
  face_scale_ = options_.normalize_faces ? face_norm_.cwiseInverse().eval()
                                         : Eigen::VectorXd::Ones(face_norm_.size()).eval();
  std::string why;
  if (!options_.IsValid(&why)) throw std::invalid_argument("FacesCollisionConstraint: " + why);
  if (options_.smoothing > 0.0 && model_->options().method != AlphaMethod::kClosedForm) {
    throw std::invalid_argument(
        "FacesCollisionConstraint: smoothing applies to the closed form only, got method " +
        AlphaMethodName(model_->options()));
  }
}

std::unique_ptr<ConstraintData> FacesCollisionConstraint::CreateData() const {
  return std::make_unique<CollisionData>(nc(), state().ndx(), nu());
}

bool FacesCollisionConstraint::Rows(const Eigen::Matrix3d& R, const Eigen::Vector3d& p,
                                    Eigen::Ref<Eigen::VectorXd> c, Eigen::MatrixXd* grad,
                                    bool boxes) const {
  const bool closed = boxes || model_->options().method == AlphaMethod::kClosedForm;
  const std::vector<PlacedShape>& shapes = boxes ? model_->bounding_boxes() : model_->shapes();
  const int nf = region_.num_faces();
  const Eigen::Vector3d d = p - region_.center;
  const double keep = 1.0 - options_.margin;
  int row = 0;
  for (int s = 0; s < model_->num_shapes(); ++s) {
    const ShapeRows& layout = layout_[static_cast<std::size_t>(s)];
    for (int j = 0; j < nf; ++j) {
      const Eigen::Vector3d f = region_.A.row(j).transpose();
      const double scale = face_scale_[j];
      const Eigen::Vector3d u = R.transpose() * f;
      const double base = f.dot(d) - keep * region_.g(j);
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
}

void FacesCollisionConstraint::CalcDiff(ConstraintData* data_base, const ConstVectorRef& x,
                                        const ConstVectorRef& u) const {
  auto* data = static_cast<CollisionData*>(data_base);
  if (!SameX(*data, x)) Calc(data, x, u);
  data->Cx = data->rows_grad;
  data->Cu.setZero();
}

std::shared_ptr<ConstraintModel> MakeCollisionConstraint(std::shared_ptr<const AlphaModel> model,
                                                         ConvexRegion region, int nu,
                                                         const CollisionConstraintOptions& options,
                                                         Eigen::VectorXd relaxation) {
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
