#include "spatialchain/sos/polynomial.h"

#include <algorithm>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "test_util.h"

namespace spatialchain {
namespace {

Eigen::Vector3d RandomPoint(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  return {u(rng), u(rng), u(rng)};
}

Polynomial RandomPolynomial(std::mt19937& rng, int degree, int terms) {
  std::uniform_int_distribution<int> e(0, degree);
  std::uniform_real_distribution<double> c(-2.0, 2.0);
  Polynomial p;
  for (int t = 0; t < terms; ++t) {
    Exponent3 ex{e(rng), e(rng), e(rng)};
    while (TotalDegree(ex) > degree) {
      --*std::max_element(ex.begin(), ex.end());
    }
    p += Polynomial::Monomial(ex, c(rng));
  }
  return p;
}

TEST(MonomialBasis, SizesOrderAndIndex) {
  for (int d = 0; d <= 6; ++d) {
    const auto basis = MonomialBasis(d);
    EXPECT_EQ(static_cast<int>(basis.size()), (d + 1) * (d + 2) * (d + 3) / 6);
    std::set<Exponent3> unique(basis.begin(), basis.end());
    EXPECT_EQ(unique.size(), basis.size());
    for (std::size_t i = 0; i < basis.size(); ++i) {
      EXPECT_LE(TotalDegree(basis[i]), d);
      EXPECT_EQ(MonomialIndex(basis[i]), static_cast<int>(i));
      if (i > 0) {
        EXPECT_TRUE(GradedLexLess(basis[i - 1], basis[i]));
      }
    }
  }
  EXPECT_EQ(MonomialBasis(1)[1], (Exponent3{1, 0, 0}));
  EXPECT_THROW(MonomialBasis(-1), std::invalid_argument);
}

TEST(Polynomial, ArithmeticMatchesEvaluation) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Polynomial p = RandomPolynomial(rng, 4, 6);
    const Polynomial q = RandomPolynomial(rng, 3, 5);
    const Eigen::Vector3d x = RandomPoint(rng);
    EXPECT_NEAR((p + q).Evaluate(x), p.Evaluate(x) + q.Evaluate(x), 1e-9);
    EXPECT_NEAR((p - q).Evaluate(x), p.Evaluate(x) - q.Evaluate(x), 1e-9);
    EXPECT_NEAR((p * q).Evaluate(x), p.Evaluate(x) * q.Evaluate(x), 1e-8);
    EXPECT_NEAR((2.5 * p).Evaluate(x), 2.5 * p.Evaluate(x), 1e-9);
    EXPECT_NEAR(q.Pow(3).Evaluate(x), std::pow(q.Evaluate(x), 3), 1e-7);
    EXPECT_LE((p * q).Degree(), p.Degree() + q.Degree());
    EXPECT_TRUE((p - p).IsZero());
    EXPECT_EQ(p + q, q + p);
  }
  EXPECT_EQ(Polynomial().Degree(), -1);
  EXPECT_EQ(Polynomial::Constant(3.0).Degree(), 0);
}

TEST(Polynomial, SubstitutionOfAffineMap) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Polynomial p = RandomPolynomial(rng, 4, 8);
    const Eigen::Matrix3d M = Eigen::Matrix3d::Random();
    const Eigen::Vector3d t = Eigen::Vector3d::Random();
    const Polynomial q = p.Substitute(M, t);
    EXPECT_LE(q.Degree(), p.Degree());
    for (int k = 0; k < 5; ++k) {
      const Eigen::Vector3d x = RandomPoint(rng);
      EXPECT_NEAR(q.Evaluate(x), p.Evaluate(M * x + t),
                  1e-8 * (1.0 + std::abs(p.Evaluate(M * x + t))));
    }
  }
}

TEST(Polynomial, GradientMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const Polynomial p = RandomPolynomial(rng, 4, 7);
    const Eigen::Vector3d x = RandomPoint(rng);
    EXPECT_TRUE(test::GradientMatches([&](const Eigen::Vector3d& y) { return p.Evaluate(y); }, x,
                                      p.Gradient(x), 1e-6, 1e-5));
  }
}

TEST(Polynomial, TermsRoundTripAndValidation) {
  Polynomial3Terms terms = {{1.0, 2, 0, 0}, {-3.0, 0, 1, 1}, {0.5, 2, 0, 0}, {4.0, 0, 0, 0}};
  const Polynomial p = Polynomial::FromTerms(terms);
  EXPECT_DOUBLE_EQ(p.Coefficient({2, 0, 0}), 1.5);  // duplicates summed
  EXPECT_DOUBLE_EQ(p.Coefficient({0, 1, 1}), -3.0);
  EXPECT_DOUBLE_EQ(p.Coefficient({1, 1, 1}), 0.0);
  EXPECT_EQ(p.terms().size(), 3u);
  EXPECT_EQ(Polynomial::FromTerms(p.ToTerms()), p);
  EXPECT_THROW(Polynomial::FromTerms({{1.0, -1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(Polynomial::FromTerms({{std::nan(""), 1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(Polynomial::Variable(3), std::invalid_argument);
  EXPECT_EQ(Polynomial::Linear({1, 0, -2}, 3).ToString(), "3 + x - 2z");
}

}  // namespace
}  // namespace spatialchain
