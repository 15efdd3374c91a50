#include "spatialchain/sos/polynomial.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace spatialchain {

bool GradedLexLess(const Exponent3& a, const Exponent3& b) {
  const int da = TotalDegree(a), db = TotalDegree(b);
  if (da != db) return da < db;
  if (a[0] != b[0]) return a[0] > b[0];
  return a[1] > b[1];
}

std::vector<Exponent3> MonomialBasis(int max_degree) {
  if (max_degree < 0) {
    throw std::invalid_argument("MonomialBasis: expected degree >= 0, got " +
                                std::to_string(max_degree));
  }
  std::vector<Exponent3> basis;
  for (int d = 0; d <= max_degree; ++d) {
    for (int ex = d; ex >= 0; --ex) {
      for (int ey = d - ex; ey >= 0; --ey) basis.push_back({ex, ey, d - ex - ey});
    }
  }
  return basis;
}

int MonomialIndex(const Exponent3& e) {
  const int d = TotalDegree(e);
  const int r = d - e[0];
  return d * (d + 1) * (d + 2) / 6 + r * (r + 1) / 2 + (r - e[1]);
}

Polynomial Polynomial::Constant(double c) {
  Polynomial p;
  p.AddTerm({0, 0, 0}, c);
  return p;
}

Polynomial Polynomial::Variable(int i) {
  if (i < 0 || i > 2) {
    throw std::invalid_argument("Polynomial::Variable: expected index 0..2, got " +
                                std::to_string(i));
  }
  Exponent3 e{0, 0, 0};
  e[i] = 1;
  return Monomial(e);
}

Polynomial Polynomial::Monomial(const Exponent3& e, double coefficient) {
  if (e[0] < 0 || e[1] < 0 || e[2] < 0) {
    throw std::invalid_argument("Polynomial::Monomial: expected exponents >= 0");
  }
  Polynomial p;
  p.AddTerm(e, coefficient);
  return p;
}

Polynomial Polynomial::Linear(const Eigen::Vector3d& w, double b) {
  Polynomial p;
  p.AddTerm({0, 0, 0}, b);
  p.AddTerm({1, 0, 0}, w.x());
  p.AddTerm({0, 1, 0}, w.y());
  p.AddTerm({0, 0, 1}, w.z());
  return p;
}

Polynomial Polynomial::FromTerms(const Polynomial3Terms& terms) {
  Polynomial p;
  for (const auto& m : terms) {
    if (m.ex < 0 || m.ey < 0 || m.ez < 0) {
      throw std::invalid_argument("Polynomial::FromTerms: expected exponents >= 0, got (" +
                                  std::to_string(m.ex) + "," + std::to_string(m.ey) + "," +
                                  std::to_string(m.ez) + ")");
    }
    if (!std::isfinite(m.coefficient)) {
      throw std::invalid_argument("Polynomial::FromTerms: expected finite coefficients");
    }
    p.AddTerm({m.ex, m.ey, m.ez}, m.coefficient);
  }
  return p;
}

Polynomial3Terms Polynomial::ToTerms() const {
  Polynomial3Terms out;
  out.reserve(terms_.size());
  for (const auto& t : terms_) {
    out.push_back({t.coefficient, t.exponent[0], t.exponent[1], t.exponent[2]});
  }
  return out;
}

void Polynomial::AddTerm(const Exponent3& e, double c) {
  if (c == 0.0) return;
  auto it = std::lower_bound(
      terms_.begin(), terms_.end(), e,
      [](const Term& t, const Exponent3& x) { return GradedLexLess(t.exponent, x); });
  if (it != terms_.end() && it->exponent == e) {
    it->coefficient += c;
    if (it->coefficient == 0.0) terms_.erase(it);
  } else {
    terms_.insert(it, Term{e, c});
  }
}

int Polynomial::Degree() const { return terms_.empty() ? -1 : TotalDegree(terms_.back().exponent); }

double Polynomial::Coefficient(const Exponent3& e) const {
  auto it = std::lower_bound(
      terms_.begin(), terms_.end(), e,
      [](const Term& t, const Exponent3& x) { return GradedLexLess(t.exponent, x); });
  return (it != terms_.end() && it->exponent == e) ? it->coefficient : 0.0;
}

double Polynomial::MaxAbsCoefficient() const {
  double m = 0.0;
  for (const auto& t : terms_) m = std::max(m, std::abs(t.coefficient));
  return m;
}

namespace {
double IntPow(double x, int n) {
  double r = 1.0;
  for (int i = 0; i < n; ++i) r *= x;
  return r;
}
}  // namespace

double Polynomial::Evaluate(const Eigen::Vector3d& x) const {
  double v = 0.0;
  for (const auto& t : terms_) {
    v += t.coefficient * IntPow(x.x(), t.exponent[0]) * IntPow(x.y(), t.exponent[1]) *
         IntPow(x.z(), t.exponent[2]);
  }
  return v;
}

Eigen::Vector3d Polynomial::Gradient(const Eigen::Vector3d& x) const {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  for (const auto& t : terms_) {
    for (int i = 0; i < 3; ++i) {
      if (t.exponent[i] == 0) continue;
      double v = t.coefficient * t.exponent[i];
      for (int k = 0; k < 3; ++k) v *= IntPow(x[k], t.exponent[k] - (k == i ? 1 : 0));
      g[i] += v;
    }
  }
  return g;
}

Polynomial& Polynomial::operator+=(const Polynomial& o) {
  for (const auto& t : o.terms_) AddTerm(t.exponent, t.coefficient);
  return *this;
}

Polynomial& Polynomial::operator-=(const Polynomial& o) {
  for (const auto& t : o.terms_) AddTerm(t.exponent, -t.coefficient);
  return *this;
}

Polynomial& Polynomial::operator*=(double s) {
  if (s == 0.0) {
    terms_.clear();
    return *this;
  }
  for (auto& t : terms_) t.coefficient *= s;
  return *this;
}

Polynomial operator*(const Polynomial& a, const Polynomial& b) {
  Polynomial out;
  for (const auto& ta : a.terms_) {
    for (const auto& tb : b.terms_) {
      out.AddTerm({ta.exponent[0] + tb.exponent[0], ta.exponent[1] + tb.exponent[1],
                   ta.exponent[2] + tb.exponent[2]},
                  ta.coefficient * tb.coefficient);
    }
  }
  return out;
}

bool Polynomial::operator==(const Polynomial& o) const {
  if (terms_.size() != o.terms_.size()) return false;
  for (std::size_t i = 0; i < terms_.size(); ++i) {
    if (terms_[i].exponent != o.terms_[i].exponent ||
        terms_[i].coefficient != o.terms_[i].coefficient) {
      return false;
    }
  }
  return true;
}

Polynomial Polynomial::Pow(int n) const {
  if (n < 0)
    throw std::invalid_argument("Polynomial::Pow: expected n >= 0, got " + std::to_string(n));
  Polynomial result = Constant(1.0);
  Polynomial base = *this;
  while (n > 0) {
    if (n & 1) result = result * base;
    n >>= 1;
    if (n > 0) base = base * base;
  }
  return result;
}

Polynomial Polynomial::Substitute(const Eigen::Matrix3d& m, const Eigen::Vector3d& t) const {
  // Powers of the three affine forms (M x + t)_i, computed once up to the largest exponent.
  int max_e = 0;
  for (const auto& term : terms_) {
    for (int i = 0; i < 3; ++i) max_e = std::max(max_e, term.exponent[i]);
  }
  std::array<std::vector<Polynomial>, 3> powers;
  for (int i = 0; i < 3; ++i) {
    const Polynomial li = Linear(m.row(i).transpose(), t[i]);
    powers[i].reserve(max_e + 1);
    powers[i].push_back(Constant(1.0));
    for (int k = 1; k <= max_e; ++k) powers[i].push_back(powers[i].back() * li);
  }
  Polynomial out;
  for (const auto& term : terms_) {
    out += term.coefficient * (powers[0][term.exponent[0]] * powers[1][term.exponent[1]] *
                               powers[2][term.exponent[2]]);
  }
  return out;
}

std::string Polynomial::ToString() const {
  if (terms_.empty()) return "0";
  std::ostringstream os;
  os.precision(10);
  bool first = true;
  for (const auto& t : terms_) {
    if (!first)
      os << (t.coefficient < 0 ? " - " : " + ");
    else if (t.coefficient < 0)
      os << "-";
    first = false;
    const double c = std::abs(t.coefficient);
    const bool constant = TotalDegree(t.exponent) == 0;
    if (constant || c != 1.0) os << c;
    static const char* names[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      if (t.exponent[i] == 0) continue;
      os << names[i];
      if (t.exponent[i] > 1) os << "^" << t.exponent[i];
    }
  }
  return os.str();
}

}  // namespace spatialchain
