// BM_HandWrittenPaperExample: an independent, plain simulation of the
// paper's example (docs/design.md §1.6), the reference that
// BM_SimulatePaperExample is measured against (issue 32, item 1). Written
// from the model's equations alone (docs/design.md §1.2): nothing of the
// simulator's code (kernels, layouts, trigger checks) is used, only the
// problem's numbers. General matrices (no use of the paper's zeros or
// structure), one RK4 step per 0.01 s interval, the same trigger rules and
// the same metrics; before timing it checks that it gets petune's trigger
// counts and messages (and reports the metrics' largest relative
// difference as a counter).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"

namespace {

// The paper example's dimensions: 4 followers, n = 2, m = ne = ny = 1, nv = 2.
constexpr int kF = 4, kn = 2, km = 1, kne = 1, knv = 2;
constexpr int kz = kn + km;   // rows of Z = col(X, U)
constexpr int kr = kn + kne;  // rows of the residual R

// Structure of arrays: the follower index innermost, so that the compiler
// vectorises every formula across the followers. The stacked state: v, then
// x, x̂, v̂, v̄, Z (kz × knv), Ŝ of every follower.
struct State {
  double v[knv];
  double x[kn][kF], xh[kn][kF], vh[knv][kF], vb[knv][kF], Z[kz][knv][kF], Sh[knv][knv][kF];
};
constexpr int kSize = sizeof(State) / sizeof(double);
static_assert(sizeof(State) == kSize * sizeof(double));
// The state as one array too (RK4's combinations are entry by entry; GCC
// defines reading a union member other than the one last written).
union Stacked {
  State s;
  double y[kSize];
};
// out = y + c k.
void Axpy(const Stacked& y, double c, const Stacked& k, Stacked& out) {
  for (int j = 0; j < kSize; ++j) out.y[j] = y.y[j] + c * k.y[j];
}
const State& AsState(const Stacked& s) { return s.s; }
State& AsState(Stacked& s) { return s.s; }

// The problem's numbers, the follower index innermost.
struct Model {
  double S[knv][knv];
  double v0[knv];
  double A[kn][kn][kF], B[kn][km][kF], C[kne][kn][kF], D[kne][km][kF], E[kn][knv][kF];
  double F[kne][knv][kF], Cm[kne][kn][kF], Dm[kne][km][kF], Fm[kne][knv][kF];
  double K[km][kn][kF], L[kn][kne][kF], x0[kn][kF];
  double M[kr][kz][kF], W[kr][knv][kF];  // M = [A B; C D], W = [E; F] (eq:5)
  double sigma[kF], rho[kF], iota_S[kF], iota_v[kF], iota_psi[kF], iota_psi_bar[kF];
  // e^{−γt} once per distinct γ and instant: decay_S[i] indexes `rates`.
  double rates[3 * kF];
  int rate_count = 0, decay_S[kF], decay_v[kF], decay_psi[kF];
  double a[kF][kF] = {};  // a[j][i] = 1: i receives from j
  double a0[kF] = {}, degree[kF] = {};
  int out_degree[kF] = {};
  double mu1, mu2, kappa, T, horizon, tol, final_window;
};

template <int R, int C>
void Copy(const Eigen::MatrixXd& m, int i, double (&out)[R][C][kF]) {
  for (int r = 0; r < R; ++r)
    for (int c = 0; c < C; ++c) out[r][c][i] = m(r, c);
}

Model FromProblem(const petune::Problem& p) {
  Model m;
  for (int r = 0; r < knv; ++r)
    for (int c = 0; c < knv; ++c) m.S[r][c] = p.system.leader.S(r, c);
  for (int j = 0; j < knv; ++j) m.v0[j] = p.system.leader.v0(j);
  for (int i = 0; i < kF; ++i) {
    const petune::FollowerModel& fm = p.system.followers[i];
    const petune::FollowerDesign& fd = p.design.followers[i];
    Copy(fm.A, i, m.A), Copy(fm.B, i, m.B), Copy(fm.C, i, m.C), Copy(fm.D, i, m.D);
    Copy(fm.E, i, m.E), Copy(fm.F, i, m.F), Copy(fm.Cm, i, m.Cm), Copy(fm.Dm, i, m.Dm);
    Copy(fm.Fm, i, m.Fm), Copy(fd.K, i, m.K), Copy(fd.L, i, m.L);
    for (int j = 0; j < kn; ++j) m.x0[j][i] = fm.x0(j);
    for (int r = 0; r < kr; ++r) {
      for (int c = 0; c < kz; ++c) {
        if (r < kn) m.M[r][c][i] = c < kn ? m.A[r][c][i] : m.B[r][c - kn][i];
        if (r >= kn) m.M[r][c][i] = c < kn ? m.C[r - kn][c][i] : m.D[r - kn][c - kn][i];
      }
      for (int c = 0; c < knv; ++c) m.W[r][c][i] = r < kn ? m.E[r][c][i] : m.F[r - kn][c][i];
    }
    m.sigma[i] = fd.sigma, m.rho[i] = fd.rho;
    m.iota_S[i] = fd.iota_S, m.iota_v[i] = fd.iota_v;
    m.iota_psi[i] = fd.iota_psi, m.iota_psi_bar[i] = fd.iota_psi_bar;
    const auto rate = [&m](double gamma) {
      for (int k = 0; k < m.rate_count; ++k)
        if (m.rates[k] == gamma) return k;
      m.rates[m.rate_count] = gamma;
      return m.rate_count++;
    };
    m.decay_S[i] = rate(fd.gamma_S), m.decay_v[i] = rate(fd.gamma_v);
    m.decay_psi[i] = rate(fd.gamma_psi);
  }
  for (const auto& [from, to] : p.system.graph.edges) {
    m.a[from - 1][to - 1] = 1.0;
    ++m.out_degree[from - 1];
  }
  for (int i : p.system.graph.leader_to) m.a0[i - 1] = 1.0;
  for (int i = 0; i < kF; ++i) {
    m.degree[i] = m.a0[i];
    for (int j = 0; j < kF; ++j) m.degree[i] += m.a[j][i];
  }
  m.mu1 = p.design.mu1, m.mu2 = p.design.mu2, m.kappa = p.design.kappa, m.T = p.design.T;
  m.horizon = p.simulation.horizon, m.tol = p.simulation.convergence_tol;
  m.final_window = p.simulation.final_window;
  return m;
}

// What is held between instants: Ŝ_i(t̄_i), Ŝ_i', the observer correction,
// ψ_i as last sent.
struct Held {
  double S_b[knv][knv][kF], dS[knv][knv][kF], corr[kn][kF], psi_sent[kne][kF];
};

// ω_i = K x̂ + (U − K X) v̂ (eq:12-2).
void Omega(const Model& m, const State& s, double (&omega)[km][kF]) {
  for (int r = 0; r < km; ++r) {
    for (int i = 0; i < kF; ++i) omega[r][i] = 0;
    for (int j = 0; j < kn; ++j)
      for (int i = 0; i < kF; ++i) omega[r][i] += m.K[r][j][i] * s.xh[j][i];
    for (int c = 0; c < knv; ++c) {
      double g[kF];
      for (int i = 0; i < kF; ++i) g[i] = s.Z[kn + r][c][i];
      for (int j = 0; j < kn; ++j)
        for (int i = 0; i < kF; ++i) g[i] -= m.K[r][j][i] * s.Z[j][c][i];
      for (int i = 0; i < kF; ++i) omega[r][i] += g[i] * s.vh[c][i];
    }
  }
}

// The right-hand side of every state (eq:1, eq:7-2-1, eq:6-1, eq:5-1-1,
// eq:5, eq:2-1, eq:11), the held values constant.
void Derivative(const Model& m, const Held& h, const Stacked& ys, Stacked& ds) {
  const State& s = AsState(ys);
  State& o = AsState(ds);
  for (int r = 0; r < knv; ++r) {
    o.v[r] = 0;
    for (int j = 0; j < knv; ++j) o.v[r] += m.S[r][j] * s.v[j];
  }
  for (int r = 0; r < knv; ++r) {
    double vb[kF] = {}, vh[kF] = {}, coupling[kF];
    for (int j = 0; j < knv; ++j) {
      for (int i = 0; i < kF; ++i) {
        vb[i] += h.S_b[r][j][i] * s.vb[j][i];
        vh[i] += h.S_b[r][j][i] * s.vh[j][i];
      }
    }
    for (int i = 0; i < kF; ++i) coupling[i] = m.a0[i] * s.v[r] - m.degree[i] * s.vb[r][i];
    for (int j = 0; j < kF; ++j)
      for (int i = 0; i < kF; ++i) coupling[i] += m.a[j][i] * s.vb[r][j];
    for (int i = 0; i < kF; ++i) {
      o.vb[r][i] = vb[i];
      o.vh[r][i] = vh[i] + m.mu2 * coupling[i];
    }
    for (int c = 0; c < knv; ++c)
      for (int i = 0; i < kF; ++i) o.Sh[r][c][i] = h.dS[r][c][i];
  }
  // R = J Z Ŝ − M Z − W, Z' = −κ (Jᵀ R Ŝᵀ − Mᵀ R), J = [I 0; 0 0].
  double R[kr][knv][kF];
  for (int r = 0; r < kr; ++r) {
    for (int c = 0; c < knv; ++c) {
      double x[kF];
      for (int i = 0; i < kF; ++i) x[i] = -m.W[r][c][i];
      if (r < kn) {
        for (int k = 0; k < knv; ++k)
          for (int i = 0; i < kF; ++i) x[i] += s.Z[r][k][i] * s.Sh[k][c][i];
      }
      for (int k = 0; k < kz; ++k)
        for (int i = 0; i < kF; ++i) x[i] -= m.M[r][k][i] * s.Z[k][c][i];
      for (int i = 0; i < kF; ++i) R[r][c][i] = x[i];
    }
  }
  for (int r = 0; r < kz; ++r) {
    for (int c = 0; c < knv; ++c) {
      double x[kF] = {};
      if (r < kn) {
        for (int k = 0; k < knv; ++k)
          for (int i = 0; i < kF; ++i) x[i] += R[r][k][i] * s.Sh[c][k][i];
      }
      for (int k = 0; k < kr; ++k)
        for (int i = 0; i < kF; ++i) x[i] -= m.M[k][r][i] * R[k][c][i];
      for (int i = 0; i < kF; ++i) o.Z[r][c][i] = -m.kappa * x[i];
    }
  }
  double u[km][kF];
  Omega(m, s, u);
  for (int r = 0; r < kn; ++r) {
    double x[kF] = {}, xh[kF];
    for (int i = 0; i < kF; ++i) xh[i] = h.corr[r][i];
    for (int j = 0; j < kn; ++j)
      for (int i = 0; i < kF; ++i)
        x[i] += m.A[r][j][i] * s.x[j][i], xh[i] += m.A[r][j][i] * s.xh[j][i];
    for (int j = 0; j < km; ++j)
      for (int i = 0; i < kF; ++i) x[i] += m.B[r][j][i] * u[j][i], xh[i] += m.B[r][j][i] * u[j][i];
    for (int j = 0; j < knv; ++j)
      for (int i = 0; i < kF; ++i)
        x[i] += m.E[r][j][i] * s.v[j], xh[i] += m.E[r][j][i] * s.vh[j][i];
    for (int i = 0; i < kF; ++i) {
      o.x[r][i] = x[i];
      o.xh[r][i] = xh[i];
    }
  }
}

// ‖e_i‖, ‖u_i‖², y_mi at y (u_i = ω_i).
struct Outputs {
  double e_norm[kF], u2[kF], ym[kne][kF], omega[km][kF];
};
void Evaluate(const Model& m, const State& s, Outputs& out) {
  Omega(m, s, out.omega);
  double e2[kF] = {}, u2[kF] = {};
  for (int r = 0; r < kne; ++r) {
    double e[kF] = {}, ym[kF] = {};
    for (int j = 0; j < kn; ++j)
      for (int i = 0; i < kF; ++i)
        e[i] += m.C[r][j][i] * s.x[j][i], ym[i] += m.Cm[r][j][i] * s.x[j][i];
    for (int j = 0; j < km; ++j)
      for (int i = 0; i < kF; ++i)
        e[i] += m.D[r][j][i] * out.omega[j][i], ym[i] += m.Dm[r][j][i] * out.omega[j][i];
    for (int j = 0; j < knv; ++j)
      for (int i = 0; i < kF; ++i) e[i] += m.F[r][j][i] * s.v[j], ym[i] += m.Fm[r][j][i] * s.v[j];
    for (int i = 0; i < kF; ++i) {
      e2[i] += e[i] * e[i];
      out.ym[r][i] = ym[i];
    }
  }
  for (int j = 0; j < km; ++j)
    for (int i = 0; i < kF; ++i) u2[i] += out.omega[j][i] * out.omega[j][i];
  for (int i = 0; i < kF; ++i) {
    out.e_norm[i] = std::sqrt(e2[i]);
    out.u2[i] = u2[i];
  }
}

// Ŝ_i' = μ1 (Σ_j a_ij Ŝ_j(t̄_j) + a_i0 S − degree Ŝ_i(t̄_i)) (eq:5-1-1).
void Slopes(const Model& m, Held& h) {
  for (int r = 0; r < knv; ++r)
    for (int c = 0; c < knv; ++c) {
      double x[kF];
      for (int i = 0; i < kF; ++i) x[i] = m.a0[i] * m.S[r][c] - m.degree[i] * h.S_b[r][c][i];
      for (int j = 0; j < kF; ++j)
        for (int i = 0; i < kF; ++i) x[i] += m.a[j][i] * h.S_b[r][c][j];
      for (int i = 0; i < kF; ++i) h.dS[r][c][i] = m.mu1 * x[i];
    }
}

// ψ_i (eq:12) and, on the sensor's instant, PETM-B (eq:26-1-1) and the
// observer's correction (eq:11), u_obs = ω_i.
void Sensor(const Model& m, const State& s, const Outputs& out, const double* decay, bool first,
            Held& h, int* counts) {
  double psi[kne][kF], d2[kF] = {};
  for (int r = 0; r < kne; ++r) {
    for (int i = 0; i < kF; ++i) psi[r][i] = -out.ym[r][i];
    for (int j = 0; j < knv; ++j)
      for (int i = 0; i < kF; ++i)
        psi[r][i] += (m.sigma[i] * m.Fm[r][j][i] - m.rho[i] * m.F[r][j][i]) * s.vb[j][i];
    for (int i = 0; i < kF; ++i)
      d2[i] += (psi[r][i] - h.psi_sent[r][i]) * (psi[r][i] - h.psi_sent[r][i]);
  }
  for (int i = 0; i < kF; ++i) {
    if (first || std::sqrt(d2[i]) > m.iota_psi[i] * decay[m.decay_psi[i]] + m.iota_psi_bar[i]) {
      if (!first) ++counts[i];
      for (int r = 0; r < kne; ++r) h.psi_sent[r][i] = psi[r][i];
    }
  }
  for (int r = 0; r < kn; ++r) {
    double c[kF] = {};
    for (int k = 0; k < kne; ++k) {
      double inn[kF];
      for (int i = 0; i < kF; ++i) inn[i] = h.psi_sent[k][i];
      for (int j = 0; j < kn; ++j)
        for (int i = 0; i < kF; ++i) inn[i] += m.Cm[k][j][i] * s.xh[j][i];
      for (int j = 0; j < km; ++j)
        for (int i = 0; i < kF; ++i) inn[i] += m.Dm[k][j][i] * out.omega[j][i];
      for (int j = 0; j < knv; ++j)
        for (int i = 0; i < kF; ++i)
          inn[i] += (m.rho[i] * m.F[k][j][i] + (1 - m.sigma[i]) * m.Fm[k][j][i]) * s.vb[j][i];
      for (int i = 0; i < kF; ++i) c[i] += m.L[r][k][i] * inn[i];
    }
    for (int i = 0; i < kF; ++i) h.corr[r][i] = c[i];
  }
}

struct Result {
  int counts_a[kF] = {}, counts_b[kF] = {}, messages = 0;
  double iae = 0, ise = 0, effort = 0, max_error = 0, final_error = 0;
  double convergence_time = std::numeric_limits<double>::quiet_NaN();
};

// The whole run in one function (everything above inlined), compiled for
// each instruction set as an independent implementation built with
// -march=native would be, chosen when the program loads.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
[[gnu::flatten, gnu::target_clones("avx2", "default")]]
#else
[[gnu::flatten]]
#endif
Result
Run(const Model& m) {
  Stacked ys{};
  State& y = AsState(ys);
  Held h{};
  for (int j = 0; j < knv; ++j) y.v[j] = m.v0[j];
  for (int j = 0; j < kn; ++j)
    for (int i = 0; i < kF; ++i) y.x[j][i] = m.x0[j][i];
  // t = 0 is an event of every channel: Ŝ_i(t̄_i) = Ŝ_i(0), v̄_i = v̂_i, ψ_i sent.
  for (int r = 0; r < knv; ++r)
    for (int i = 0; i < kF; ++i) {
      y.vb[r][i] = y.vh[r][i];
      for (int c = 0; c < knv; ++c) h.S_b[r][c][i] = y.Sh[r][c][i];
    }
  Slopes(m, h);
  Outputs out;
  Evaluate(m, y, out);
  Result res;
  Sensor(m, y, out, nullptr, true, h, res.counts_b);
  double prev_sum_e = 0, prev_sum_e2 = 0, prev_sum_u2 = 0, prev_max = 0, t_prev = 0;
  const double final_from = m.horizon - m.final_window - 1e-12;
  const auto sample = [&](double t, bool first) {
    double max_e = 0, sum_e = 0, sum_e2 = 0, sum_u2 = 0;
    for (int i = 0; i < kF; ++i) {
      max_e = std::max(max_e, out.e_norm[i]);
      sum_e += out.e_norm[i];
      sum_e2 += out.e_norm[i] * out.e_norm[i];
      sum_u2 += out.u2[i];
    }
    res.max_error = std::max(res.max_error, max_e);
    if (t >= final_from) res.final_error = std::max(res.final_error, max_e);
    if (first) {
      if (max_e < m.tol) res.convergence_time = 0;
    } else {
      const double dt = t - t_prev;
      res.iae += 0.5 * dt * (sum_e + prev_sum_e);
      res.ise += 0.5 * dt * (sum_e2 + prev_sum_e2);
      res.effort += 0.5 * dt * (sum_u2 + prev_sum_u2);
      if (max_e >= m.tol) {
        res.convergence_time = std::numeric_limits<double>::quiet_NaN();
      } else if (prev_max >= m.tol) {
        res.convergence_time = t_prev + dt * (prev_max - m.tol) / (prev_max - max_e);
      }
    }
    prev_sum_e = sum_e, prev_sum_e2 = sum_e2, prev_sum_u2 = sum_u2, prev_max = max_e;
    t_prev = t;
  };
  sample(0.0, true);
  Stacked k1, k2, k3, k4, p;
  double t = 0;
  for (long k = 1; k * m.T <= m.horizon + 1e-9 * m.T; ++k) {
    const double t_next = static_cast<double>(k) * m.T;
    const double dt = t_next - t;
    Derivative(m, h, ys, k1);
    Axpy(ys, 0.5 * dt, k1, p);
    Derivative(m, h, p, k2);
    Axpy(ys, 0.5 * dt, k2, p);
    Derivative(m, h, p, k3);
    Axpy(ys, dt, k3, p);
    Derivative(m, h, p, k4);
    // y + h/6 (k1 + 2 k2 + 2 k3 + k4)
    Axpy(k1, 2.0, k2, p);
    Axpy(p, 2.0, k3, p);
    Axpy(p, 1.0, k4, p);
    Axpy(ys, dt / 6.0, p, ys);
    t = t_next;
    Evaluate(m, y, out);
    double decay[3 * kF];
    for (int j = 0; j < m.rate_count; ++j) decay[j] = std::exp(-m.rates[j] * t);
    // PETM-A (eq:26, "or"): every agent on the pre-event states, then the
    // broadcasts and the slopes.
    double dS[kF] = {}, dv[kF] = {};
    for (int r = 0; r < knv; ++r) {
      for (int i = 0; i < kF; ++i) dv[i] += (y.vh[r][i] - y.vb[r][i]) * (y.vh[r][i] - y.vb[r][i]);
      for (int c = 0; c < knv; ++c)
        for (int i = 0; i < kF; ++i)
          dS[i] += (y.Sh[r][c][i] - h.S_b[r][c][i]) * (y.Sh[r][c][i] - h.S_b[r][c][i]);
    }
    bool any = false;
    for (int i = 0; i < kF; ++i) {
      if (!(std::sqrt(dS[i]) > m.iota_S[i] * decay[m.decay_S[i]] ||
            std::sqrt(dv[i]) > m.iota_v[i] * decay[m.decay_v[i]]))
        continue;
      any = true;
      ++res.counts_a[i];
      res.messages += m.out_degree[i];
      for (int r = 0; r < knv; ++r) {
        y.vb[r][i] = y.vh[r][i];
        for (int c = 0; c < knv; ++c) h.S_b[r][c][i] = y.Sh[r][c][i];
      }
    }
    if (any) Slopes(m, h);
    Sensor(m, y, out, decay, false, h, res.counts_b);
    sample(t, false);
  }
  for (int i = 0; i < kF; ++i) res.messages += res.counts_b[i];
  return res;
}

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), 1e-300});
}

void BM_HandWrittenPaperExample(benchmark::State& state) {
  const petune::Problem problem = petune::PaperExampleProblem();
  const Model model = FromProblem(problem);
  if (problem.design.followers[0].Ts != problem.design.T || problem.simulation.max_step < model.T) {
    state.SkipWithError("written for T = Ts = max_step only");
    return;
  }
  // The same trigger counts and messages as petune's simulator, the metrics
  // to round-off.
  const Result mine = Run(model);
  const petune::SimulationResult r = petune::Simulate(problem, petune::RunOptions{false, false});
  for (int i = 0; i < kF; ++i) {
    if (r.channel(petune::Channel::kA).counts[i] != mine.counts_a[i] ||
        r.channel(petune::Channel::kB).counts[i] != mine.counts_b[i]) {
      state.SkipWithError("trigger counts differ from petune's simulator");
      return;
    }
  }
  if (r.messages != mine.messages) {
    state.SkipWithError("messages differ from petune's simulator");
    return;
  }
  const double metrics_diff =
      std::max({RelativeDifference(r.iae, mine.iae), RelativeDifference(r.ise, mine.ise),
                RelativeDifference(r.control_effort, mine.effort),
                RelativeDifference(r.final_error, mine.final_error),
                RelativeDifference(r.max_error, mine.max_error),
                RelativeDifference(r.convergence_time, mine.convergence_time)});
  for (auto _ : state) {
    const Result x = Run(model);
    benchmark::DoNotOptimize(x.messages);
    benchmark::DoNotOptimize(x.iae);
  }
  state.counters["messages"] = mine.messages;
  state.counters["metrics_rel_diff"] = metrics_diff;
}
BENCHMARK(BM_HandWrittenPaperExample)->Unit(benchmark::kMillisecond);

}  // namespace
