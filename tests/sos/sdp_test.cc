#include "spatialchain/sos/sdp.h"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

namespace spatialchain {
namespace {

// min 2 X01 + x0 + 2 x1  s.t.  X00 = 1, X11 = 1, x0 + x1 = 1  (X ⪰ 0 2x2, x ≥ 0):
// optimum −2 + 1 = −1 at X = [1 −1; −1 1], x = (1, 0), y = (−1, −1, 1).
SdpProblem SmallProblem() {
  SdpProblem p;
  p.blocks = {{SdpBlock::Kind::kPsd, 2}, {SdpBlock::Kind::kNonnegative, 2}};
  p.objective = {{0, 0, 1, 1.0}, {1, 0, 0, 1.0}, {1, 1, 1, 2.0}};
  p.constraints = {{{0, 0, 0, 1.0}}, {{0, 1, 1, 1.0}}, {{1, 0, 0, 1.0}, {1, 1, 1, 1.0}}};
  p.rhs = Eigen::Vector3d(1, 1, 1);
  return p;
}

Eigen::MatrixXd Dense(const SdpProblem& p, const std::vector<SdpEntry>& entries, int block) {
  const int n = p.blocks[block].size;
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
  for (const auto& e : entries) {
    if (e.block != block) continue;
    M(e.row, e.col) += e.value;
    if (e.row != e.col) M(e.col, e.row) += e.value;
  }
  return M;
}

double Inner(const SdpProblem& p, const std::vector<SdpEntry>& entries,
             const std::vector<Eigen::MatrixXd>& X) {
  double s = 0.0;
  for (std::size_t b = 0; b < p.blocks.size(); ++b) {
    const Eigen::MatrixXd M = Dense(p, entries, static_cast<int>(b));
    if (p.blocks[b].kind == SdpBlock::Kind::kPsd)
      s += (M.array() * X[b].array()).sum();
    else
      s += M.diagonal().dot(X[b].col(0));
  }
  return s;
}

// A random problem with a strictly feasible primal (X0 ≻ 0 defines b) and dual (C = Z0 + Σ y0 A).
SdpProblem RandomProblem(std::mt19937& rng, int n, int nlp, int m) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SdpProblem p;
  p.blocks = {{SdpBlock::Kind::kPsd, n}, {SdpBlock::Kind::kNonnegative, nlp}};
  std::vector<Eigen::MatrixXd> X0 = {Eigen::MatrixXd::Identity(n, n),
                                     Eigen::MatrixXd::Ones(nlp, 1)};
  Eigen::VectorXd y0(m);
  for (int i = 0; i < m; ++i) y0[i] = u(rng);
  Eigen::MatrixXd C0 = Eigen::MatrixXd::Identity(n, n);
  Eigen::VectorXd c_lp = Eigen::VectorXd::Ones(nlp);
  p.rhs.resize(m);
  for (int i = 0; i < m; ++i) {
    std::vector<SdpEntry> A;
    for (int r = 0; r < n; ++r)
      for (int c = r; c < n; ++c) {
        if (u(rng) < 0.0) continue;
        const double v = u(rng);
        A.push_back({0, r, c, v});
        C0(r, c) += y0[i] * v;
        if (r != c) C0(c, r) += y0[i] * v;
      }
    for (int r = 0; r < nlp; ++r) {
      const double v = u(rng);
      A.push_back({1, r, r, v});
      c_lp[r] += y0[i] * v;
    }
    p.constraints.push_back(A);
    p.rhs[i] = Inner(p, A, X0);
  }
  for (int r = 0; r < n; ++r)
    for (int c = r; c < n; ++c) p.objective.push_back({0, r, c, C0(r, c)});
  for (int r = 0; r < nlp; ++r) p.objective.push_back({1, r, r, c_lp[r]});
  return p;
}

class SdpBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(SdpBackends, SolvesSmallProblemInOurSignConvention) {
  const auto solver = MakeSdpSolver(GetParam());
  EXPECT_EQ(solver->id(), GetParam());
  const SdpProblem p = SmallProblem();
  const SdpResult r = solver->Solve(p);
  ASSERT_EQ(r.status, SdpStatus::kOptimal) << r.message;
  EXPECT_NEAR(r.objective, -1.0, 1e-6);
  EXPECT_NEAR(r.dual_objective, -1.0, 1e-6);
  ASSERT_EQ(r.dual.size(), 3);
  EXPECT_NEAR(r.dual[0], -1.0, 1e-5);
  EXPECT_NEAR(r.dual[1], -1.0, 1e-5);
  EXPECT_NEAR(r.dual[2], 1.0, 1e-5);
  ASSERT_EQ(r.primal.size(), 2u);
  EXPECT_NEAR(r.primal[0](0, 1), -1.0, 1e-5);
  EXPECT_NEAR(r.primal[1](0, 0), 1.0, 1e-5);
  EXPECT_NEAR(r.primal[1](1, 0), 0.0, 1e-5);
}

TEST_P(SdpBackends, RandomProblemsSatisfyOptimalityConditions) {
  std::mt19937 rng(11);
  const auto solver = MakeSdpSolver(GetParam());
  for (int trial = 0; trial < 5; ++trial) {
    const SdpProblem p = RandomProblem(rng, 4, 3, 6);
    const SdpResult r = solver->Solve(p);
    ASSERT_TRUE(SdpSucceeded(r.status)) << r.message;
    // Primal feasibility and X ⪰ 0.
    for (int i = 0; i < p.num_constraints(); ++i) {
      EXPECT_NEAR(Inner(p, p.constraints[i], r.primal), p.rhs[i], 1e-5);
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ex(r.primal[0]);
    EXPECT_GT(ex.eigenvalues().minCoeff(), -1e-6);
    EXPECT_GT(r.primal[1].minCoeff(), -1e-6);
    // Dual slack Z = C − Σ y A ⪰ 0 and zero duality gap.
    Eigen::MatrixXd Z = Dense(p, p.objective, 0);
    Eigen::VectorXd z_lp = Dense(p, p.objective, 1).diagonal();
    for (int i = 0; i < p.num_constraints(); ++i) {
      Z -= r.dual[i] * Dense(p, p.constraints[i], 0);
      z_lp -= r.dual[i] * Dense(p, p.constraints[i], 1).diagonal();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ez(Z);
    EXPECT_GT(ez.eigenvalues().minCoeff(), -1e-6);
    EXPECT_GT(z_lp.minCoeff(), -1e-6);
    EXPECT_NEAR(r.primal_objective, r.dual_objective, 1e-5 * (1 + std::abs(r.dual_objective)));
    EXPECT_NEAR(Inner(p, p.objective, r.primal), r.primal_objective, 1e-6);
    EXPECT_NEAR(p.rhs.dot(r.dual), r.dual_objective, 1e-6);
  }
}

TEST_P(SdpBackends, BackendsAgree) {
  std::mt19937 rng(12);
  const auto a = MakeSdpSolver(GetParam());
  const auto b = MakeSdpSolver(GetParam() == "csdp" ? "dsdp" : "csdp");
  for (int trial = 0; trial < 3; ++trial) {
    const SdpProblem p = RandomProblem(rng, 5, 2, 7);
    const SdpResult ra = a->Solve(p), rb = b->Solve(p);
    ASSERT_TRUE(SdpSucceeded(ra.status) && SdpSucceeded(rb.status))
        << SdpStatusName(ra.status) << " " << ra.message << " / " << SdpStatusName(rb.status) << " "
        << rb.message << " objectives " << ra.primal_objective << " " << ra.dual_objective << " / "
        << rb.primal_objective << " " << rb.dual_objective;
    EXPECT_NEAR(ra.objective, rb.objective, 1e-5 * (1 + std::abs(ra.objective)));
  }
}

TEST_P(SdpBackends, ReportsPrimalInfeasibility) {
  // x ≥ 0 with x = −1.
  SdpProblem p;
  p.blocks = {{SdpBlock::Kind::kNonnegative, 1}, {SdpBlock::Kind::kPsd, 2}};
  p.objective = {{0, 0, 0, 1.0}, {1, 0, 0, 1.0}};
  p.constraints = {{{0, 0, 0, 1.0}}, {{1, 0, 0, 1.0}, {1, 1, 1, 1.0}}};
  p.rhs = Eigen::Vector2d(-1.0, 1.0);
  const SdpResult r = MakeSdpSolver(GetParam())->Solve(p);
  EXPECT_FALSE(SdpSucceeded(r.status)) << SdpStatusName(r.status);
  EXPECT_EQ(r.status, SdpStatus::kPrimalInfeasible) << r.message;
}

TEST_P(SdpBackends, RejectsInvalidProblemsWithoutCallingTheLibrary) {
  const auto solver = MakeSdpSolver(GetParam());
  SdpProblem p = SmallProblem();
  p.constraints[0][0].row = 1;  // lower triangle
  p.constraints[0][0].col = 0;
  SdpResult r = solver->Solve(p);
  EXPECT_EQ(r.status, SdpStatus::kInvalidProblem);
  EXPECT_NE(r.message.find("row <= col"), std::string::npos) << r.message;
  p = SmallProblem();
  p.constraints[2].push_back({1, 0, 1, 1.0});  // off-diagonal in an LP block
  EXPECT_EQ(solver->Solve(p).status, SdpStatus::kInvalidProblem);
  p = SmallProblem();
  p.rhs.resize(2);
  EXPECT_EQ(solver->Solve(p).status, SdpStatus::kInvalidProblem);
  p = SmallProblem();
  p.constraints[1].clear();
  EXPECT_EQ(solver->Solve(p).status, SdpStatus::kInvalidProblem);
  p = SmallProblem();
  p.objective.push_back(p.objective[0]);  // duplicate
  EXPECT_EQ(solver->Solve(p).status, SdpStatus::kInvalidProblem);
}

TEST_P(SdpBackends, ConcurrentCallsAreSerialisedAndAgree) {
  std::mt19937 rng(13);
  std::vector<SdpProblem> problems;
  for (int i = 0; i < 6; ++i) problems.push_back(RandomProblem(rng, 4, 2, 5));
  const auto solver = MakeSdpSolver(GetParam());
  std::vector<double> serial;
  for (const auto& p : problems) serial.push_back(solver->Solve(p).objective);
  std::vector<double> a(problems.size()), b(problems.size());
  std::thread t1([&] {
    for (std::size_t i = 0; i < problems.size(); ++i) a[i] = solver->Solve(problems[i]).objective;
  });
  std::thread t2([&] {
    for (std::size_t i = 0; i < problems.size(); ++i) b[i] = solver->Solve(problems[i]).objective;
  });
  t1.join();
  t2.join();
  for (std::size_t i = 0; i < problems.size(); ++i) {
    EXPECT_EQ(a[i], serial[i]);
    EXPECT_EQ(b[i], serial[i]);
  }
}

// Runs `fn` with stdout and stderr redirected to a file; returns what was written.
template <typename Fn>
std::string CaptureOutput(Fn fn) {
  std::fflush(stdout);
  std::fflush(stderr);
  char path[] = "/tmp/sc_sdp_captureXXXXXX";
  const int fd = mkstemp(path);
  const int saved_out = dup(1), saved_err = dup(2);
  dup2(fd, 1);
  dup2(fd, 2);
  fn();
  std::fflush(stdout);
  std::fflush(stderr);
  dup2(saved_out, 1);
  dup2(saved_err, 2);
  close(saved_out);
  close(saved_err);
  close(fd);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::remove(path);
  return text;
}

TEST_P(SdpBackends, IgnoresParamFileAndPrintsNothing) {
  std::mt19937 rng(14);
  const SdpProblem p = RandomProblem(rng, 4, 2, 5);
  const auto solver = MakeSdpSolver(GetParam());
  const SdpResult reference = solver->Solve(p);
  ASSERT_EQ(reference.status, SdpStatus::kOptimal);

  // A directory whose param.csdp would make CSDP stop after one iteration and print a lot.
  char dir[] = "/tmp/sc_sdp_paramXXXXXX";
  ASSERT_NE(mkdtemp(dir), nullptr);
  const std::string param = std::string(dir) + "/param.csdp";
  {
    std::ofstream f(param);
    f << "axtol=1.0e-1\natytol=1.0e-1\nobjtol=1.0e-1\npinftol=1.0e8\ndinftol=1.0e8\n"
         "maxiter=1\nminstepfrac=0.90\nmaxstepfrac=0.97\nminstepp=1.0e-8\nminstepd=1.0e-8\n"
         "usexzgap=1\ntweakgap=0\naffine=0\nprintlevel=4\nperturbobj=0\nfastmode=0\n";
  }
  char cwd[4096];
  ASSERT_NE(getcwd(cwd, sizeof cwd), nullptr);
  ASSERT_EQ(chdir(dir), 0);
  SdpResult in_dir;
  const std::string output = CaptureOutput([&] { in_dir = solver->Solve(p); });
  ASSERT_EQ(chdir(cwd), 0);
  std::remove(param.c_str());
  rmdir(dir);

  EXPECT_EQ(output, "");
  EXPECT_EQ(in_dir.status, reference.status);
  EXPECT_EQ(in_dir.objective, reference.objective);
  EXPECT_EQ(in_dir.dual, reference.dual);
}

TEST_P(SdpBackends, FailuresPrintNothing) {
  SdpProblem p;
  p.blocks = {{SdpBlock::Kind::kNonnegative, 1}, {SdpBlock::Kind::kPsd, 2}};
  p.objective = {{0, 0, 0, 1.0}, {1, 0, 0, 1.0}};
  p.constraints = {{{0, 0, 0, 1.0}}, {{1, 0, 0, 1.0}, {1, 1, 1, 1.0}}};
  p.rhs = Eigen::Vector2d(-1.0, 1.0);
  const auto solver = MakeSdpSolver(GetParam());
  EXPECT_EQ(CaptureOutput([&] { solver->Solve(p); }), "");
}

INSTANTIATE_TEST_SUITE_P(Sdp, SdpBackends, ::testing::Values("csdp", "dsdp"));

TEST(SdpFactory, RejectsUnknownIdsAndBadOptions) {
  EXPECT_EQ(SdpSolverIds(), (std::vector<std::string>{"csdp", "dsdp"}));
  EXPECT_THROW(MakeSdpSolver("sdpa"), std::invalid_argument);
  SdpOptions o;
  o.tolerance = 0.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("tolerance"), std::string::npos);
  EXPECT_THROW(MakeSdpSolver("csdp", o), std::invalid_argument);
  o = SdpOptions{};
  o.max_iterations = 0;
  EXPECT_THROW(MakeSdpSolver("dsdp", o), std::invalid_argument);
}

}  // namespace
}  // namespace spatialchain
