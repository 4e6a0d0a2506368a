// The parameter space: decision vector x <-> design. Optimisers see x in
// internal coordinates (log10 of the value for log-scaled parameters, of
// −pole for log-scaled poles) within box bounds; Decode applies x to the
// starting problem in a fixed order — numbers, then gains, then the period
// fractions (T_max depends on μ, 𝒯_max,i on K_i, L_i) — so that every point
// of a space built only from certified parameterisations is certified.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "petune/core/model.hpp"
#include "petune/theory/graph_algebra.hpp"
#include "petune/tuning/spec.hpp"

namespace petune::tuning {

class ParameterSpace {
 public:
  // Throws InputError when a parameter does not fit the problem.
  ParameterSpace(const Problem& base, std::vector<FreeParameter> parameters);

  std::size_t dimension() const { return lower_.size(); }
  const std::vector<double>& lower() const { return lower_; }  // internal coordinates
  const std::vector<double>& upper() const { return upper_; }
  // One name per variable: "iota_psi.2", "K_poles.1[0]", "mu1".
  const std::vector<std::string>& names() const { return names_; }

  // The starting point: the spec's initial values, else the base design's
  // (clamped into the bounds).
  std::vector<double> Initial() const;

  // `design` (of the base problem's system) in internal coordinates, clamped
  // into the bounds: how a known design (e.g. a tuned best.json) becomes a
  // starting point. Parameterisations that cannot be inverted (LQR / Kalman
  // weights) take the middle of their range, and poles only their real
  // parts, so Decode(Coordinates(d)) need not be d exactly.
  std::vector<double> Coordinates(const Design& design) const;

  // The base problem with x applied. Throws petune::Error (InputError or
  // NumericalError) when the design cannot be built.
  Problem Decode(const std::vector<double>& x) const;

  // x in the parameters' own units (the inverse of the internal scaling).
  std::vector<double> External(const std::vector<double>& x) const;
  std::vector<double> Internal(const std::vector<double>& external) const;

  // Coordinates worth moving together (TuningProblem::coordinate_groups):
  // each per-follower parameter's entry over all its followers, and per
  // follower its PETM thresholds (iota_*), its decay rates (gamma_*) and
  // all of its variables. Groups of one coordinate are left out.
  std::vector<std::vector<std::size_t>> CoordinateGroups() const;

  const Problem& base() const { return base_; }
  const std::vector<FreeParameter>& parameters() const { return parameters_; }

 private:
  struct Block {
    std::size_t parameter;  // index into parameters_
    int follower;           // 1-based; 0 = shared
    std::size_t offset;     // first variable
    std::size_t width;
  };
  std::vector<double> Extract(const Design& design, bool use_spec_initial) const;

  Problem base_;
  std::vector<FreeParameter> parameters_;
  std::vector<Block> blocks_;
  std::vector<double> lower_, upper_;
  std::vector<std::string> names_;
  std::vector<bool> log_, negate_;  // per variable
  // With a T_fraction parameter: the graph's ‖H‖ and ‖P H‖ (ComputeTMax,
  // which do not depend on μ), computed once so that decoding does not solve
  // the graph's Lyapunov equation per point; or why they cannot be computed
  // (thrown as a NumericalError by Decode, as ComputeTMax would).
  std::shared_ptr<const theory::TMaxDetails> graph_t_max_;
  std::string graph_t_max_error_;
  // *graph_t_max_, or the NumericalError of its computation.
  const theory::TMaxDetails& GraphTMax() const;
};

// The problem a search starts from when its file leaves gains out (parsed
// with io::ParseOptions::allow_missing_gains): each missing K_i / L_i that a
// free parameter sets (K_poles, K_lqr, K / L_poles, L_kalman, L, for all
// followers or for i) becomes that parameterisation at the parameter's
// `initial` values, else at the middle of its bounds: distinct poles spread
// evenly over the middle of the box (k/(n+1) of the range, k = 1..n, in the
// parameter's scale), LQR / Kalman weights at the centre, both Hurwitz by
// construction; gain entries at the centre only when that closed loop is
// Hurwitz (otherwise an InputError naming the gain). A gain that no free
// parameter sets: io::RequireGains's InputError. `notes` (when given) gets
// one line per gain set, for the caller to announce.
Problem WithStartingGains(Problem problem, const std::vector<FreeParameter>& parameters,
                          std::vector<std::string>* notes = nullptr);

}  // namespace petune::tuning
