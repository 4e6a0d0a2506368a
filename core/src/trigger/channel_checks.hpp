// Private to petune::core: the decisions of each trigger channel at one
// sampling instant (the rows of petune/core/channels.hpp), called by the
// integration loop of simulate.cpp in the table's order (docs/design.md §1):
// PETM-A of all agents on the pre-event states, then, per follower on its
// sensor grid, PETM-B, the observer correction and PETM-C. One file each:
// petm_a.cpp, petm_b.cpp, petm_c.cpp, sensor_instant.cpp (the correction and
// a lane group's instant); losses, delays and draws in network_model.hpp and
// random_draws.hpp.
#pragma once

#include "simulator/simulator_impl.hpp"

namespace petune::internal {

// PETM-A (eq:26, eq:9, eq:10-3) at t: every agent decides on the pre-event
// states, then the agents that fired broadcast Ŝ_i, v̂_i (out-degree messages
// each) and the observers' slopes are updated. The lane groups' decisions
// are in c.lane_instant (their last RK4 stage made them at t).
void CheckPetmA(const Simulator::Impl& s, SimulationContext::Buffers& c, double t,
                const RunOptions& options, SimulationResult& r);

// Follower i's first measurement (t = 0, after Psi()): h.psi_sent = ψ_i − n,
// h.ym_sent = y_mi + n with the instant's noise n (SimulationOptions::
// measurement_noise; n = 0 and no draw when it is off).
void MeasurementAtSensorInstant(const Simulator::Impl& s, int i, FollowerHeld& h);

// PETM-B of follower i (eq:26-1-1, eq:17-2 / eq:17-2-1 / eq:17-2-2) at one of
// its sensor instants t, on ψ_i (or y_mi) of the outputs just evaluated.
// `psi_ready`: h.psi is ψ_i already; `lane_distance`: the distance without
// noise (both from the follower's lane group; the distance only when the
// noise is off).
void CheckPetmB(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r, bool psi_ready = false,
                const double* lane_distance = nullptr);

// The observer correction of eq:11 held on the next sensor interval, from the
// signal PETM-B holds and the input the observer sees (the applied u_i, or ω_i
// with observer_input = omega).
void CorrectObserver(const Simulator::Impl& s, SimulationContext::Buffers& c, int i);

// PETM-C of follower i (eq:26-1-1-1, eq:26-1-1-1-1) at t: ω_i against the
// held actuator value; on a trigger the actuator takes ω_i and the outputs
// are re-evaluated with the new input.
void CheckPetmC(const Simulator::Impl& s, SimulationContext::Buffers& c, int i, double t,
                const RunOptions& options, SimulationResult& r);

// PETM-B, the observer correction and PETM-C at t of the four followers of
// lane group k, all at a sensor instant, in that order per channel: the
// followers are independent at a sensor instant (their draws count on
// their own streams), so ψ_i and the corrections are computed by the lane
// kernel, four at a time.
// `decided`: what the group's last RK4 stage decided at t (LaneInstant:
// PETM-B and PETM-C there unless noise or delays leave them to the scalar
// checks).
void SensorInstantOfGroup(const Simulator::Impl& s, SimulationContext::Buffers& c, int k, double t,
                          const RunOptions& options, SimulationResult& r,
                          const LaneInstant& decided);

}  // namespace petune::internal
