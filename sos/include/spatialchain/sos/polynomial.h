// Real polynomials in three variables (x, y, z) of any degree, as the SOS programs need them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/formulation/shape.h"

namespace spatialchain {

// Exponents (ex, ey, ez) of one monomial x^ex y^ey z^ez.
using Exponent3 = std::array<int, 3>;

inline int TotalDegree(const Exponent3& e) { return e[0] + e[1] + e[2]; }

// Sparse polynomial: terms kept sorted (graded lexicographic order of the exponents) with no
// duplicate exponents and no zero coefficients, so equal polynomials compare equal.
class Polynomial {
 public:
  struct Term {
    Exponent3 exponent{0, 0, 0};
    double coefficient = 0.0;
  };

  Polynomial() = default;
  static Polynomial Constant(double c);
  static Polynomial Variable(int i);  // x_i, i ∈ {0, 1, 2}
  static Polynomial Monomial(const Exponent3& e, double coefficient = 1.0);
  // w·x + b.
  static Polynomial Linear(const Eigen::Vector3d& w, double b = 0.0);
  // From the shape module's monomial lists (duplicates are summed). Throws on a negative
  // exponent or a non-finite coefficient.
  static Polynomial FromTerms(const Polynomial3Terms& terms);
  Polynomial3Terms ToTerms() const;

  const std::vector<Term>& terms() const { return terms_; }
  bool IsZero() const { return terms_.empty(); }
  // Highest total degree of a term; -1 for the zero polynomial.
  int Degree() const;
  double Coefficient(const Exponent3& e) const;
  double MaxAbsCoefficient() const;

  double Evaluate(const Eigen::Vector3d& x) const;
  Eigen::Vector3d Gradient(const Eigen::Vector3d& x) const;

  // q(x) = p(M x + t) for an affine map (e.g. x -> R x + p).
  Polynomial Substitute(const Eigen::Matrix3d& m, const Eigen::Vector3d& t) const;
  Polynomial Pow(int n) const;

  Polynomial& operator+=(const Polynomial& o);
  Polynomial& operator-=(const Polynomial& o);
  Polynomial& operator*=(double s);
  friend Polynomial operator+(Polynomial a, const Polynomial& b) { return a += b; }
  friend Polynomial operator-(Polynomial a, const Polynomial& b) { return a -= b; }
  friend Polynomial operator*(Polynomial a, double s) { return a *= s; }
  friend Polynomial operator*(double s, Polynomial a) { return a *= s; }
  friend Polynomial operator*(const Polynomial& a, const Polynomial& b);
  Polynomial operator-() const { return *this * -1.0; }
  bool operator==(const Polynomial& o) const;
  bool operator!=(const Polynomial& o) const { return !(*this == o); }

  std::string ToString() const;

 private:
  void AddTerm(const Exponent3& e, double c);  // keeps the invariants
  std::vector<Term> terms_;
};

// Graded lexicographic order: lower total degree first, then by (ex, ey, ez) descending.
bool GradedLexLess(const Exponent3& a, const Exponent3& b);

// All monomials of total degree ≤ max_degree in graded lexicographic order (the basis z of a
// Gram form σ = zᵀ Q z of degree 2·max_degree). C(max_degree + 3, 3) of them.
std::vector<Exponent3> MonomialBasis(int max_degree);

// Position of `e` in MonomialBasis(TotalDegree(e)) and in every longer basis (the graded order
// makes the index independent of the basis length).
int MonomialIndex(const Exponent3& e);

}  // namespace spatialchain
