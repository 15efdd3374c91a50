// SpatialChainController's problem, kept across ticks: updated in place while its structure
// fits this tick's task (else built afresh), with the rows the safety check and the warm start
// need.
#include <exception>
#include <string>

#include "spatial_chain_impl.h"
#include "spatial_chain_test_hooks.h"

namespace spatialchain {

// The problem of this tick's task: the last one updated in place when its structure fits,
// else a new build (and new data; a backend then meets a new structure).
void SpatialChainController::Impl::BuildOrUpdateProblem() {
  if (chain && chain->Fits(task)) {
    chain->Update(measured, task);
    return;
  }
  chain.reset();
  data.reset();
  chain.emplace(robot, measured, task);
  data.emplace(CreateProblemData(chain->problem()));
  if (internal::spatial_chain_test_hooks.problem_built) {
    internal::spatial_chain_test_hooks.problem_built();
  }
}

// RowActive of every stacked row of the problem into active_rows.
void SpatialChainController::Impl::ActiveRows() {
  const StagewiseProblem& p = chain->problem();
  active_rows.assign(p.nc_total(), 1);
  const int n = p.num_stages();
  int row = 0;
  for (int k = 0; k <= n; ++k) {
    for (const auto& c : k < n ? p.stage(k).constraints : p.terminal().constraints) {
      for (const LinkConstraint& link : links) {
        if (link.model.get() != c.get()) continue;
        for (int i = 0; i < c->nc(); ++i) active_rows[row + i] = link.model->RowActive(i);
      }
      row += c->nc();
    }
  }
}

// This tick's problem with its links relaxed for `recovery` (RelaxCrossedLinks) and its rows;
// false (cmd->reason) when a model rejects it.
bool SpatialChainController::Impl::BuildProblem(ControlCommand* cmd, double recovery) {
  try {
    for (LinkConstraint& link : links) {
      if (!link.relaxed) continue;
      link.relaxation.setZero();
      link.model->SetRelaxation(link.relaxation);
      link.relaxed = false;
    }
    BuildOrUpdateProblem();
    RelaxCrossedLinks(recovery, cmd);
    internal::CollisionRows(chain->problem(), task.constraints, &collision_rows);
    ActiveRows();
  } catch (const std::exception& e) {
    chain.reset();  // an update cut short leaves it unspecified
    data.reset();
    has_problem = false;
    cmd->reason = std::string("problem rejected: ") + e.what();
    return false;
  }
  has_problem = true;
  return true;
}

}  // namespace spatialchain
