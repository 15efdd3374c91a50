// Internal: the SDP backends and the lock that serialises every call into the SDP libraries.
#pragma once

#include <memory>
#include <mutex>

#include "spatialchain/sos/sdp.h"

namespace spatialchain::sdp_internal {

// CSDP and DSDP keep global state; one process-wide mutex guards both.
std::mutex& LibraryMutex();

std::unique_ptr<SdpSolver> MakeCsdpSolver(const SdpOptions& options);
std::unique_ptr<SdpSolver> MakeDsdpSolver(const SdpOptions& options);

// Sizes of the blocks and their offsets (the problems are validated before).
int TotalSize(const SdpProblem& problem);

}  // namespace spatialchain::sdp_internal
