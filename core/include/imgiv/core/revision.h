#pragma once
// Revisions: stamps that name a content. Every call to newRevision() returns a number that no
// earlier call returned (in any thread of the process). A variable of Values and a Factor each
// carry one, renewed whenever their content changes and copied along with it, so equal stamps
// mean equal contents and SparseLinearSystem::linearize can keep a factor's linearization
// while neither the factor nor its variables changed (the window's old factors at the next
// keyframe's first linearization: iSAM's "relinearize only what moved", exactly).
#include <cstdint>

namespace imgiv {

using Revision = std::uint64_t;

/// A stamp never returned before; never 0 (0 means "unknown").
Revision newRevision();

}  // namespace imgiv
