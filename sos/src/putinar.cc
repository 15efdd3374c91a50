#include "spatialchain/sos/putinar.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace spatialchain {

bool SosOptions::IsValid(std::string* why) const {
  if (degree < 0 || degree > 12) {
    if (why) *why = "SosOptions.degree: expected 0..12, got " + std::to_string(degree);
    return false;
  }
  if (backend != "csdp" && backend != "dsdp") {
    if (why) *why = "SosOptions.backend: expected \"csdp\" or \"dsdp\", got \"" + backend + "\"";
    return false;
  }
  return sdp.IsValid(why);
}

PutinarProgram::PutinarProgram(std::vector<Polynomial> inequalities, const Eigen::AlignedBox3d& box,
                               const SosOptions& options)
    : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument(why);
  if (inequalities.empty()) {
    throw std::invalid_argument("PutinarProgram: expected at least one inequality, got 0");
  }
  const Eigen::Vector3d half = 0.5 * (box.max() - box.min());
  if (!box.min().allFinite() || !box.max().allFinite() || !(half.minCoeff() > 0.0)) {
    throw std::invalid_argument("PutinarProgram: expected a finite box with positive extents");
  }
  scale_ = half;
  offset_ = box.center();
  const Eigen::Matrix3d S = scale_.asDiagonal();

  degree_ = std::max(1, options.degree);
  for (std::size_t i = 0; i < inequalities.size(); ++i) {
    if (inequalities[i].IsZero()) {
      throw std::invalid_argument("PutinarProgram: inequality " + std::to_string(i) +
                                  " is the zero polynomial");
    }
    degree_ = std::max(degree_, inequalities[i].Degree());
    Polynomial f = inequalities[i].Substitute(S, offset_);
    f *= 1.0 / f.MaxAbsCoefficient();
    scaled_.push_back(std::move(f));
  }

  // Multipliers: σ_0 (times 1) and σ_i (times f_i), each with its monomial basis.
  std::vector<const Polynomial*> factors;
  const Polynomial one = Polynomial::Constant(1.0);
  factors.push_back(&one);
  multiplier_degrees_.push_back(2 * (degree_ / 2));
  for (const auto& f : scaled_) {
    factors.push_back(&f);
    multiplier_degrees_.push_back(2 * ((degree_ - f.Degree()) / 2));
  }

  // Scalar multipliers share one LP block; the others get a PSD block each.
  std::vector<int> block_of(factors.size()), slot_of(factors.size(), 0);
  int lp_block = -1, lp_size = 0;
  const bool use_sigma0 = true;
  for (std::size_t k = 0; k < factors.size(); ++k) {
    if (k == 0 && !use_sigma0) continue;
    const int nbasis = static_cast<int>(MonomialBasis(multiplier_degrees_[k] / 2).size());
    if (nbasis == 1) {
      if (lp_block < 0) {
        lp_block = static_cast<int>(sdp_.blocks.size());
        sdp_.blocks.push_back({SdpBlock::Kind::kNonnegative, 0});
      }
      block_of[k] = lp_block;
      slot_of[k] = lp_size++;
    } else {
      block_of[k] = static_cast<int>(sdp_.blocks.size());
      sdp_.blocks.push_back({SdpBlock::Kind::kPsd, nbasis});
    }
  }
  if (lp_block >= 0) sdp_.blocks[lp_block].size = lp_size;

  // Coefficient matching: entry (block, a, b) of the matrix of monomial α collects the
  // coefficients c_γ of f_k with β_a + β_b + γ = α (for a < b it stands for (a,b) and (b,a)).
  std::map<int, std::map<std::tuple<int, int, int>, double>> rows;  // MonomialIndex → entries
  for (std::size_t k = 0; k < factors.size(); ++k) {
    if (k == 0 && !use_sigma0) continue;
    const auto basis = MonomialBasis(multiplier_degrees_[k] / 2);
    const int nb = static_cast<int>(basis.size());
    for (int a = 0; a < nb; ++a) {
      for (int b = a; b < nb; ++b) {
        for (const auto& t : factors[k]->terms()) {
          const Exponent3 alpha{basis[a][0] + basis[b][0] + t.exponent[0],
                                basis[a][1] + basis[b][1] + t.exponent[1],
                                basis[a][2] + basis[b][2] + t.exponent[2]};
          const int r = nb == 1 ? slot_of[k] : a;
          const int c = nb == 1 ? slot_of[k] : b;
          rows[MonomialIndex(alpha)][{block_of[k], r, c}] += t.coefficient;
        }
      }
    }
  }
  const int nmon = static_cast<int>(MonomialBasis(degree_).size());
  row_of_monomial_.assign(nmon, -1);
  for (const auto& [mon, entries] : rows) {
    std::vector<SdpEntry> list;
    for (const auto& [key, v] : entries) {
      if (v != 0.0) list.push_back({std::get<0>(key), std::get<1>(key), std::get<2>(key), v});
    }
    if (list.empty()) continue;
    if (mon == 0) {
      sdp_.objective = std::move(list);
    } else {
      row_of_monomial_[mon] = static_cast<int>(sdp_.constraints.size());
      sdp_.constraints.push_back(std::move(list));
    }
  }
  sdp_.rhs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(sdp_.constraints.size()));
  solver_ = MakeSdpSolver(options.backend, options.sdp);
}

PutinarProgram::Bound PutinarProgram::UpperBound(const Polynomial& target) const {
  if (target.Degree() > degree_) {
    throw std::invalid_argument(
        "PutinarProgram::UpperBound: expected a target of degree <= " + std::to_string(degree_) +
        ", got " + std::to_string(target.Degree()));
  }
  Bound out;
  const Polynomial scaled = target.Substitute(scale_.asDiagonal(), offset_);
  const double constant = scaled.Coefficient({0, 0, 0});
  double kappa = 0.0;
  for (const auto& t : scaled.terms()) {
    if (TotalDegree(t.exponent) > 0) kappa = std::max(kappa, std::abs(t.coefficient));
  }
  if (kappa == 0.0) {  // constant target: nothing to certify
    out.status = SdpStatus::kOptimal;
    out.value = constant;
    out.argmax = offset_;
    out.message = "constant target";
    return out;
  }
  SdpProblem problem = sdp_;
  for (const auto& t : scaled.terms()) {
    if (TotalDegree(t.exponent) == 0) continue;
    const int row = row_of_monomial_[MonomialIndex(t.exponent)];
    if (row < 0) {
      // No multiplier produces this monomial: t − ℓ cannot be in the module at this degree.
      out.status = SdpStatus::kPrimalInfeasible;
      out.message = "the certificate cannot produce monomial " +
                    Polynomial::Monomial(t.exponent).ToString() + " at degree " +
                    std::to_string(degree_);
      return out;
    }
    problem.rhs[row] = -t.coefficient / kappa;
  }
  const SdpResult r = solver_->Solve(problem);
  out.status = r.status;
  out.message = r.message;
  out.sdp_iterations = r.iterations;
  out.value = constant + kappa * r.objective;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    Exponent3 e{0, 0, 0};
    e[i] = 1;
    const int row = row_of_monomial_[MonomialIndex(e)];
    if (row >= 0 && row < r.dual.size()) m[i] = -r.dual[row];  // m_α = −y_α
  }
  out.argmax = scale_.cwiseProduct(m) + offset_;
  return out;
}

}  // namespace spatialchain
