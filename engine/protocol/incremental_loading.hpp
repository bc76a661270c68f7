#pragma once
// Quasi-static loading by displacement increments (LoadingOptions::Method::Fire): the boundary moves by an
// increment, the free spheres follow a secant predictor (the last increment's displacement field, scaled:
// exact while the response is linear), and FIRE (fire_relaxation.hpp) relaxes the residual to static
// equilibrium; bonds that fail meanwhile break, and the relaxation goes on at the same boundary position.
// The curve holds one point per increment, at equilibrium, so its kinetic energy is the relaxation's
// residue and the quasi-static check reads it as in dynamic loading.
//
// Increments: increment_m at the start and after new breakage, else growing 4-fold per increment up to
// elastic_increment_m but at most half the travel at which the largest bond utilization, extrapolated
// linearly, reaches 1: each bond failure is approached geometrically down to min_increment_m, so the peak
// of a brittle specimen (the force at its first failure) is resolved to that. The step count is every force
// evaluation: predictor chunks and FIRE iterations.
// Equilibrium: the free spheres' residual (2-norm) at most fire.force_tolerance x the largest boundary force
// so far, and no sphere's above fire.sphere_force_tolerance x the weakest bond's strength x max(1 - u, 0.05),
// u the largest bond utilization (incremental_loading.cpp).
#include "engine/protocol/loading.hpp"

namespace gmdem::protocol {

LoadingResult run_incremental_loading(Simulation& sim, LoadingDriver& driver, const LoadingOptions& options,
                                      const LoadingHooks& hooks);

}  // namespace gmdem::protocol
