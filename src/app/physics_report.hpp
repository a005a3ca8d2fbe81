#pragma once
// What a scene switches on and what each part costs (`tubebed check CASE`): the fluid, the
// particles, each fluid force, rotation and contact history, and warnings about models the
// scene enables but cannot need. The costs come from a short calibration run of the scene
// itself on the ranks given (a few fluid steps from the inserted bed, once with every model
// and once without each optional force), not from a table.

#include "config/case.hpp"
#include "parallel/communicator.hpp"

#include <string>

namespace tubebed::app {

// The checks a run makes before its first step that need more than the case file's schema: the
// mesh (built or read) against the species, the insertion zones against the tube, the DEM step
// against the Hertz contact times, the fluid settings and the coupling's names and sub-steps.
// Throws InputError as the run would, so that `tubebed check` fails where `tubebed run` would.
void checkBeforeRun(const config::Case& simulation_case);

// The listing as YAML comment lines (so that it can follow the resolved case on stdout).
// measure = false: the models and warnings only. Collective when measuring.
std::string physicsReport(const config::Case& simulation_case, const parallel::Communicator& comm,
                          bool measure);

} // namespace tubebed::app
