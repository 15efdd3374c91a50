// Upper bounds of a polynomial over a semialgebraic set by a Putinar certificate (truncated
// quadratic module) in Gram-matrix form, solved as an SDP:
//
//   minimise t  s.t.  t − ℓ(x) = σ_0(x) + Σ_i σ_i(x) f_i(x),  σ_i = z_iᵀ Q_i z_i,  Q_i ⪰ 0,
//
// over W = {x : f_1(x) ≥ 0, …, f_m(x) ≥ 0}. Every t found bounds max_W ℓ from above; the bound is
// exact for linear ℓ over polytopes (degree 1, an LP), ellipsoids (degree 2) and SOS-convex sets
// such as Σ (x_i/a_i)^4 ≤ 1 (degree 4). The dual (moment) solution's linear moments are the
// maximiser x* when the bound is exact, and in every case the gradient of the bound with
// respect to the coefficients of a linear ℓ (the envelope theorem).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "spatialchain/sos/polynomial.h"
#include "spatialchain/sos/sdp.h"

namespace spatialchain {

struct SosOptions {
  // Degree D of the certificate: every σ_i f_i has degree ≤ D, σ_0 degree 2⌊D/2⌋ and σ_i
  // degree 2⌊(D − deg f_i)/2⌋. D is raised to the smallest admissible value (max deg f_i and
  // deg ℓ), so 0 means "lowest": an LP for polytopes, degree 2 for ellipsoids.
  int degree = 0;
  std::string backend = "csdp";  // "csdp" | "dsdp"
  SdpOptions sdp;
  bool IsValid(std::string* why) const;
};

class PutinarProgram {
 public:
  struct Bound {
    SdpStatus status = SdpStatus::kNumericalFailure;
    double value = 0.0;                                // t ≥ max_W ℓ
    Eigen::Vector3d argmax = Eigen::Vector3d::Zero();  // linear moments of the dual solution
    int sdp_iterations = -1;
    std::string message;
  };

  // `box` must contain W: the variables are rescaled to it (x = S x̃ + o) for conditioning.
  // Throws std::invalid_argument for no inequalities, a zero inequality, an empty or flat box,
  // or invalid options.
  PutinarProgram(std::vector<Polynomial> inequalities, const Eigen::AlignedBox3d& box,
                 const SosOptions& options);

  // Solves one SDP. Throws std::invalid_argument if deg ℓ exceeds degree(); an SDP that fails
  // is reported in Bound::status.
  Bound UpperBound(const Polynomial& target) const;

  int degree() const { return degree_; }
  // Degree of σ_0 (index 0) and of σ_i (index i, multiplying inequality i − 1).
  const std::vector<int>& multiplier_degrees() const { return multiplier_degrees_; }
  const SdpProblem& sdp_template() const { return sdp_; }  // rhs zero; for diagnostics
  const SdpSolver& solver() const { return *solver_; }
  const SosOptions& options() const { return options_; }

 private:
  std::vector<Polynomial> scaled_;  // f_i(S x̃ + o) / max|coeff|
  Eigen::Vector3d scale_, offset_;  // x = S x̃ + o
  SosOptions options_;
  int degree_ = 0;
  std::vector<int> multiplier_degrees_;
  SdpProblem sdp_;                    // objective = constant coefficients, rows = monomials
  std::vector<int> row_of_monomial_;  // MonomialIndex(α) → SDP row, −1 when no entry produces α
  std::shared_ptr<const SdpSolver> solver_;
};

}  // namespace spatialchain
