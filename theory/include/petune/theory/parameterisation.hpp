// Certified-by-construction parameterisations for the tuners (docs/design.md §2):
// gains that are Hurwitz by construction (closed-loop poles through SLICOT
// SB01BD, LQR / Kalman weights through SB02OD) and sampling periods as a
// fraction θ ∈ (0, 1) of their bound, so every point a tuner proposes is
// certified (given the assumptions hold).
//
// Sign convention: u = K x (eq:12-2), so the closed loops are A + B K and
// A + L C_m (eq:11), both Hurwitz.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <vector>

#include "petune/core/model.hpp"

namespace petune::theory {

struct TMaxDetails;  // graph_algebra.hpp

// K (m × n) with eig(A + B K) = poles (SB01BD). `poles` has n entries; the
// non-real ones come in conjugate pairs (any order: they are paired here).
// Throws InputError for a wrong count or an unpaired complex pole, and
// NumericalError when SB01BD cannot assign them all (uncontrollable modes)
// or the placed eigenvalues miss the request: to 1e-5 of the poles' size or,
// for nearly repeated poles (whose eigenvalues are ill-conditioned, so no
// solver computes them that well), the characteristic polynomial to 1e-10
// of its coefficients' bound; and when stable poles give a closed loop that
// is not Hurwitz. A repeated pole is accepted (its polynomial is exact).
Eigen::MatrixXd GainFromPoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const std::vector<std::complex<double>>& poles);

// L (n × ny) with eig(A + L C_m) = poles: the dual, GainFromPoles(Aᵀ, C_mᵀ)ᵀ.
Eigen::MatrixXd ObserverGainFromPoles(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Cm,
                                      const std::vector<std::complex<double>>& poles);

// LQR: K = −R⁻¹ Bᵀ X with Q + AᵀX + XA − X B R⁻¹ Bᵀ X = 0 (SB02OD, stabilising
// solution), minimising ∫ xᵀQx + uᵀRu. Q ⪰ 0 (n × n), R ≻ 0 (m × m).
// Throws InputError for bad weights, NumericalError when SB02OD fails (e.g.
// (A, B) not stabilisable) or the residual / Hurwitz check fails.
Eigen::MatrixXd LqrGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

// Kalman (dual LQR): L = −P C_mᵀ V⁻¹ with A P + P Aᵀ − P C_mᵀ V⁻¹ C_m P + W = 0,
// i.e. L = LqrGain(Aᵀ, C_mᵀ, W, V)ᵀ. W ⪰ 0 process, V ≻ 0 measurement weight.
Eigen::MatrixXd KalmanGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Cm,
                           const Eigen::MatrixXd& W, const Eigen::MatrixXd& V);

// θ · max for θ ∈ (0, 1) and a positive finite max. Throws InputError
// otherwise (θ names the offending fraction).
double PeriodFromFraction(double theta, double max);

// T = θ_T · T_max(μ_max, graph) (eq:10-1).
double CertifiedT(double theta_T, const System& system, double mu_max);
// The same from the graph's quantities computed once (ComputeTMax at any μ):
// equal to the above, bit for bit.
double CertifiedT(double theta_T, const TMaxDetails& graph, double mu_max);

// 𝒯^i = θ_i · 𝒯_max,i(K_i, L_i): eq:16-1, and with PETM-C the minimum of
// eq:16-1 and eq:16-1-2-1.
double CertifiedTs(double theta, const FollowerModel& follower, const Eigen::MatrixXd& K,
                   const Eigen::MatrixXd& L, bool petm_c);
// The bound CertifiedTs takes a fraction of: 𝒯_max,i (eq:16-1), with PETM-C
// its minimum with eq:16-1-2-1.
double SensorPeriodBound(const FollowerModel& follower, const Eigen::MatrixXd& K,
                         const Eigen::MatrixXd& L, bool petm_c);

// Sets design.T = θ_T · T_max and every design.followers[i].Ts = θ_i ·
// 𝒯_max,i from the problem's current μ1, μ2, K_i, L_i and PETM-C setting.
// `theta_Ts` has one entry per follower, or one shared entry.
void ApplyPeriodFractions(Problem& problem, double theta_T, const std::vector<double>& theta_Ts);

}  // namespace petune::theory
