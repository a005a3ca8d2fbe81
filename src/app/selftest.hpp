#pragma once
// `tubebed selftest CASE`: drives every communication path once on the case's mesh and
// partition — halo exchange, particle migration, ghost build, scatter-add — and checks each
// result against what it must be. A Fault names the first check that failed. Useful on a new
// cluster or MPI installation before a long run.

#include "app/domain.hpp"
#include "config/case.hpp"
#include "parallel/communicator.hpp"

namespace tubebed::app {

void runSelfTest(const config::Case& simulation_case, const Domain& domain,
                 const parallel::Communicator& comm);

} // namespace tubebed::app
