// Collision constraints c(x) ≤ 0 of one link on its body pose x ∈ PoseSpace (SPEC §2, §3).
//
// Form "alpha" (the paper's), one row:   c = α(x) − (1 − margin).
// Form "faces" (smooth), one row per (shape, face), shape-major:
//   c_{s,j} = [F_j (p − c) + h_s(Rᵀ F_jᵀ) − (1 − margin) g_j] / n_j,
// n_j = ‖F_j‖ when normalize_faces (each row is then the signed distance, in metres, by which
// the shape's farthest point crosses the scaled face), else 1 (SPEC's expression as written).
// Form "vertices" (smooth, for smooth solvers): as "faces", but a shape that is
// conv(points) ⊕ ball(r) (box, polytope, sphere, capsule: Shape::Generators) gets one row per
// (face, point), c = [F_j (p − c + R g_i) + r‖F_j‖ − (1 − margin) g_j] / n_j, instead of the
// row with h_s, whose kinks (box corners, capsule ends) stall Newton-type solvers; the maximum
// over i of these rows is the "faces" row exactly. Other shapes keep their "faces" row.
// All rows ≤ 0 ⇔ α ≤ 1 − margin; margin is a relative shrink of the region about its centre.
//
// Relaxation r ≥ 0 (one per row, optional): rows become c − r ≤ 0. A controller sets r to the
// rows' values at the current pose when the link already crosses its freshly built region, so
// that standing still stays feasible and the link may not cross any further.
//
// In place (issue #16): a controller keeps one constraint per link across ticks and writes each
// tick's region and relaxation into it (SetRegion, SetRelaxation), so that the problem's
// structure, its data and a backend's workspace stay. The faces / vertices forms keep rows for
// options.face_capacity faces (at least the first region's); the rows of the slots beyond the
// region's faces are neutral: c = kNeutralRow, zero gradient. A region with more faces than the
// capacity does not fit (SetRegion returns false): the caller builds a new constraint.
//
// Both use an AlphaModel (closed form or SOS). Jacobians by the envelope theorem (alpha.h);
// Cu = 0 (the knot is the link pose; nu is the stage's control size). Calc/CalcDiff of the
// closed form do not allocate. With SOS, Calc stores the solution in the Data and CalcDiff
// reuses it when called at the same x; an SDP failure makes the row fall back to the shapes'
// bounding boxes (a conservative upper bound) and is counted in CollisionData::sdp_failures.
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/models.h"
#include "spatialchain/sos/alpha.h"
#include "spatialchain/sos/region.h"

namespace spatialchain {

enum class CollisionForm { kAlpha, kFaces, kVertices };
// "alpha" | "faces" | "vertices"; throws std::invalid_argument otherwise.
CollisionForm ParseCollisionForm(const std::string& name);
const char* CollisionFormName(CollisionForm form);

struct CollisionConstraintOptions {
  CollisionForm form = CollisionForm::kAlpha;
  double margin = 0.0;          // in [0, 1): α ≤ 1 − margin
  double smoothing = 0.0;       // faces form, closed form only: support over-estimate δ ≥ 0 [m]
  bool normalize_faces = true;  // faces form: rows divided by ‖F_j‖
  int face_capacity = 0;        // faces forms: rows for this many faces at least (≥ 0)
  bool IsValid(std::string* why) const;
};

struct CollisionData : ConstraintData {
  CollisionData(int nc, int ndx, int nu);
  AlphaResult last;           // alpha form: result of the last Calc
  Eigen::MatrixXd rows_grad;  // nc x 6, faces form: gradients found by the last Calc
  Eigen::Matrix<double, 7, 1> x_calc = Eigen::Matrix<double, 7, 1>::Zero();
  bool has_calc = false;
  long revision_calc = -1;     // the model's revision() at the last Calc
  int sdp_failures = 0;        // Calc calls in which an SDP failed (fallback used)
  bool used_fallback = false;  // in the last Calc
};

// What every form shares: updates in place between evaluations.
class CollisionConstraint : public ConstraintModel {
 public:
  static constexpr double kNeutralRow = -1.0;  // value of a row beyond the region's faces

  using ConstraintModel::ConstraintModel;
  // Writes a region {x : A x ≤ b} with scaling centre `center` into the model (validated as
  // ConvexRegion::IsValid; throws std::invalid_argument with the reason, the model unchanged).
  // Returns false, the model unchanged, when it has more faces than face_capacity(). The faces
  // forms do not allocate here for up to 64 faces; the alpha form copies the region.
  virtual bool SetRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                         const Eigen::Ref<const Eigen::VectorXd>& b,
                         const Eigen::Vector3d& center) = 0;
  // One value ≥ 0 per row (neutral rows ignore theirs); throws std::invalid_argument otherwise.
  virtual void SetRelaxation(const Eigen::Ref<const Eigen::VectorXd>& relaxation) = 0;
  virtual int face_capacity() const = 0;
  // False for a neutral row (a face slot beyond the region's faces).
  virtual bool RowActive(int row) const = 0;
  // A new constraint of the present region and relaxation with rows for its faces only, as
  // MakeCollisionConstraint builds it: a self-contained copy (snapshots of a tick's problem).
  virtual std::shared_ptr<CollisionConstraint> Unpadded() const = 0;
  // Counts SetRegion / SetRelaxation: a Data's cached evaluation is of one revision.
  long revision() const { return revision_; }

 protected:
  long revision_ = 0;
};

class AlphaCollisionConstraint final : public CollisionConstraint {
 public:
  // Validates the region (throws std::invalid_argument with the reason).
  AlphaCollisionConstraint(std::shared_ptr<const AlphaModel> model, ConvexRegion region, int nu,
                           double margin = 0.0, Eigen::VectorXd relaxation = {});
  std::string name() const override { return "collision_alpha"; }
  std::unique_ptr<ConstraintData> CreateData() const override;
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

  const AlphaModel& model() const { return *model_; }
  const ConvexRegion& region() const { return region_; }
  double margin() const { return margin_; }
  const Eigen::VectorXd& relaxation() const { return relaxation_; }
  bool SetRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b,
                 const Eigen::Vector3d& center) override;
  void SetRelaxation(const Eigen::Ref<const Eigen::VectorXd>& relaxation) override;
  int face_capacity() const override { return std::numeric_limits<int>::max(); }
  bool RowActive(int) const override { return true; }
  std::shared_ptr<CollisionConstraint> Unpadded() const override;

 private:
  std::shared_ptr<const AlphaModel> model_;
  ConvexRegion region_;
  double margin_;
  Eigen::VectorXd relaxation_;  // nc, zeros when none
};

class FacesCollisionConstraint final : public CollisionConstraint {
 public:
  FacesCollisionConstraint(std::shared_ptr<const AlphaModel> model, ConvexRegion region, int nu,
                           const CollisionConstraintOptions& options,
                           Eigen::VectorXd relaxation = {});
  std::string name() const override { return split_ ? "collision_vertices" : "collision_faces"; }
  std::unique_ptr<ConstraintData> CreateData() const override;
  void Calc(ConstraintData* data, const ConstVectorRef& x, const ConstVectorRef& u) const override;
  void CalcDiff(ConstraintData* data, const ConstVectorRef& x,
                const ConstVectorRef& u) const override;

  const AlphaModel& model() const { return *model_; }
  // The present region (a copy of its faces).
  ConvexRegion region() const;
  const CollisionConstraintOptions& options() const { return options_; }
  const Eigen::VectorXd& relaxation() const { return relaxation_; }
  bool SetRegion(const Eigen::Ref<const Eigen::MatrixX3d>& A,
                 const Eigen::Ref<const Eigen::VectorXd>& b,
                 const Eigen::Vector3d& center) override;
  void SetRelaxation(const Eigen::Ref<const Eigen::VectorXd>& relaxation) override;
  int face_capacity() const override { return static_cast<int>(A_.rows()); }
  bool RowActive(int row) const override;
  std::shared_ptr<CollisionConstraint> Unpadded() const override;

 private:
  // Row values and (optionally) gradients; returns false when an SDP failed somewhere.
  bool Rows(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, Eigen::Ref<Eigen::VectorXd> c,
            Eigen::MatrixXd* grad, bool boxes) const;

  // Per shape: split into generator points (form "vertices") or one support row per face.
  struct ShapeRows {
    bool split = false;
    Eigen::Matrix3Xd points;  // body frame
    double radius = 0.0;
    int per_face = 1;  // rows per face slot
    int first = 0;     // first row of the shape (its face_capacity() slots follow)
  };

  std::shared_ptr<const AlphaModel> model_;
  CollisionConstraintOptions options_;
  bool split_;
  std::vector<ShapeRows> layout_;
  // The region in face_capacity() slots, the first nf_ in use: normals, g_j = b_j − A_j c.
  Eigen::MatrixX3d A_;
  Eigen::VectorXd b_, g_;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  int nf_ = 0;
  Eigen::VectorXd face_norm_, face_scale_;  // per face: ‖A_j‖, row scale (1/‖A_j‖ or 1)
  Eigen::VectorXd relaxation_;              // nc, zeros when none
};

// The form chosen in `options`; `relaxation` empty or one value ≥ 0 per row of that form.
std::shared_ptr<CollisionConstraint> MakeCollisionConstraint(
    std::shared_ptr<const AlphaModel> model, ConvexRegion region, int nu,
    const CollisionConstraintOptions& options, Eigen::VectorXd relaxation = {});

}  // namespace spatialchain
