// Gradient consistency of whole problems (`spatialchain gradcheck`): every model of a stage-wise
// problem — propagation per stage, residuals, constraints, the SOS variants of its collision
// constraints, and the condensed gradient / Gauss-Newton Hessian / constraint Jacobian — checked
// against central finite differences (ocp/numdiff_check.h) at seeded random points.
//
// Points of sample i: controls drawn in their bounds, every seventh exactly at its lower and
// every seventh at its upper bound (joints end the step at their limits), rolled out from x_0;
// the model is checked at its knot of that rollout, which samples i ≡ 1 (mod 4) perturb along
// a random tangent, samples i ≡ 2 move onto the boundary of constraints (max_i c_i = 0: shapes
// touching faces, links on their planes) and samples i ≡ 3 give pose knots a quaternion with
// w ≈ 0 (rotations near π). The random generator of sample i depends only on the seed, the
// problem and model names, the stage and i, so `sample` replays one point.
#pragma once

#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "spatialchain/ocp/numdiff_check.h"
#include "spatialchain/ocp/problem.h"

namespace spatialchain {

struct GradcheckOptions {
  int samples = 12;
  unsigned seed = 1;
  int sample = -1;  // ≥ 0: only this sample of every model (replay)
  bool sos = true;  // also the SOS α (CSDP, DSDP) of collision constraints that allow it
  int sos_samples =
      4;  // SDPs are slow: at most this many samples per SOS model (0-3: one per kind)
  NumDiffOptions numdiff;                                // closed-form models
  NumDiffOptions sos_numdiff = {1e-4, 1e-3, 1e-2, 1.0};  // SOS: SDP values are ~1e-8 accurate
  bool IsValid(std::string* why) const;
};

// The outcome for one model over all its samples.
struct ModelReport {
  std::string problem, name;
  int stage = -1;  // stage of the model (num_stages: terminal); -1: the whole problem
  int samples = 0;
  double max_rel_error = 0.0;
  int worst_sample = -1;
  std::string worst_entry;           // "Cx(0,3)", or the error message of a throwing model
  Eigen::VectorXd worst_x, worst_u;  // point of the worst sample (x empty: whole problem)
  int kinks = 0;
  bool pass = true;
};

struct GradcheckReport {
  std::vector<ModelReport> models;
  bool pass = true;
  int ExitCode() const { return pass ? 0 : 1; }
};

// One model, checkable at sample i: draws that sample's point with `rng`, stores it in x / u and
// returns the comparison.
struct CheckableModel {
  std::string problem, name;
  int stage = -1;
  bool sos = false;  // checked with sos_samples and sos_numdiff
  std::function<JacobianCheck(std::mt19937& rng, int sample, const NumDiffOptions& options,
                              Eigen::VectorXd* x, Eigen::VectorXd* u)>
      check;
};

// Every model of `problem` (see the header comment). Collision constraints (sos/
// collision_constraint.h) whose shapes all have a polynomial description get SOS variants with
// the same region, form, margin and relaxation, named "<name>[sos-csdp]" and "[sos-dsdp]".
std::vector<CheckableModel> ProblemModels(const std::string& problem_name,
                                          std::shared_ptr<const StagewiseProblem> problem,
                                          const GradcheckOptions& options);

// A model of your own (e.g. a new constraint) on a state space, with the given point sampler.
using PointSampler =
    std::function<void(std::mt19937& rng, int sample, Eigen::VectorXd* x, Eigen::VectorXd* u)>;
CheckableModel ConstraintCheck(const std::string& problem, const std::string& name, int stage,
                               std::shared_ptr<const ConstraintModel> model, PointSampler sampler,
                               bool sos = false);

// Runs every model; throws std::invalid_argument for invalid options. A model that throws is
// reported as failing with the message as its worst entry.
GradcheckReport RunGradcheck(const std::vector<CheckableModel>& models,
                             const GradcheckOptions& options);

// The seeded generator of one sample (what RunGradcheck hands to CheckableModel::check).
std::mt19937 SampleRng(unsigned seed, const CheckableModel& model, int sample);

}  // namespace spatialchain
