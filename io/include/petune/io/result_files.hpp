// Result files of a simulation (`petune simulate --out DIR`, and the design
// runs of tune/pareto): CSV for plotting, JSON for scripts.
#pragma once

#include <string>

#include "petune/core/model.hpp"
#include "petune/core/simulator.hpp"

namespace petune::io {

// trajectories.csv: t, v_1..v_nv, then per follower i: r<i>_k (reference
// −F_i v), y<i>_k (y_mi), e<i>_k, u<i>_k, e<i>_norm. Needs recorded
// trajectories (RunOptions::record_trajectories).
void WriteTrajectoriesCsv(const std::string& file, const Problem& problem,
                          const SimulationResult& result);

// events.csv: channel,follower,t — one row per trigger (t > 0), sorted by time.
void WriteEventsCsv(const std::string& file, const SimulationResult& result);

// Writes DIR/trajectories.csv, DIR/events.csv, DIR/summary.json (ResultToJson)
// and DIR/problem.json (the complete problem that was simulated), creating
// DIR if needed. Throws petune::Error when a file cannot be written.
void WriteSimulationDirectory(const std::string& dir, const Problem& problem,
                              const SimulationResult& result);

}  // namespace petune::io
