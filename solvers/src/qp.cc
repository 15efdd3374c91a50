#include "spatialchain/solvers/qp.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

namespace spatialchain {
namespace {

std::string Dims(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + "x" + std::to_string(cols);
}

bool Fail(std::string* why, const std::string& message) {
  if (why != nullptr) *why = message;
  return false;
}

// A constraint block: matrix m×n with vector of length m.
bool CheckBlock(const char* name, const Eigen::MatrixXd& A, const Eigen::VectorXd& b, int n,
                std::string* why) {
  if (b.size() == 0 && A.size() == 0) return true;
  if (A.rows() != b.size() || A.cols() != n) {
    return Fail(why, std::string(name) + ": expected A " + Dims(b.size(), n) + ", got " +
                         Dims(A.rows(), A.cols()));
  }
  if (!A.allFinite() || !b.allFinite()) return Fail(why, std::string(name) + ": non-finite data");
  return true;
}

bool CheckBound(const char* name, const Eigen::VectorXd& v, int n, std::string* why) {
  if (v.size() == 0) return true;
  if (v.size() != n) {
    return Fail(why, std::string(name) + ": expected " + std::to_string(n) +
                         " entries (or none), got " + std::to_string(v.size()));
  }
  if (v.hasNaN()) return Fail(why, std::string(name) + ": NaN entry");
  return true;
}

}  // namespace

const char* ToString(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kNonConvex:
      return "non_convex";
    case QpStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

bool QpProblem::IsValid(std::string* why) const {
  const int n = num_variables();
  if (Q.rows() != n || Q.cols() != n) {
    return Fail(why, "Q: expected " + Dims(n, n) + " (c has " + std::to_string(n) +
                         " entries), got " + Dims(Q.rows(), Q.cols()));
  }
  if (!Q.allFinite() || !c.allFinite()) return Fail(why, "Q, c: non-finite data");
  const double scale = std::max(1.0, n > 0 ? Q.cwiseAbs().maxCoeff() : 0.0);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < i; ++j) {
      if (std::abs(Q(i, j) - Q(j, i)) > 1e-9 * scale) {
        return Fail(why,
                    "Q: not symmetric at (" + std::to_string(i) + ", " + std::to_string(j) + ")");
      }
    }
  }
  return CheckBlock("equalities", A_eq, b_eq, n, why) &&
         CheckBlock("inequalities", A_in, b_in, n, why) && CheckBound("lower", lower, n, why) &&
         CheckBound("upper", upper, n, why);
}

bool QpOptions::IsValid(std::string* why) const {
  if (max_iterations < 1) {
    return Fail(why, "max_iterations: expected >= 1, got " + std::to_string(max_iterations));
  }
  const std::pair<const char*, double> positive[] = {
      {"feasibility_tolerance", feasibility_tolerance},
      {"dependency_tolerance", dependency_tolerance},
      {"definiteness_tolerance", definiteness_tolerance}};
  for (const auto& [name, value] : positive) {
    if (!(value > 0.0 && value < 1.0)) {
      return Fail(why, std::string(name) + ": expected in (0, 1), got " + std::to_string(value));
    }
  }
  return true;
}

}  // namespace spatialchain
