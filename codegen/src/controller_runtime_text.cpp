// The design-independent C99 text of the deployable controller (see
// controller_text.hpp). The arithmetic mirrors core/src/kernels/follower_kernel_impl.hpp
// and core/src/simulator/simulate.cpp term by term (the same formulas in the same
// order of additions) so that the generated code reproduces the simulator's
// trigger instants; tests/codegen/test_export_c.cpp checks it.
#include "controller_text.hpp"

namespace petune::codegen::internal {

const char kControllerSourceBody[] = R"C(
#define NV PETUNE_NV

static petune_real_t petune_fabs(petune_real_t x) { return x < 0.0 ? -x : x; }

/* 1 when x[0..size) are all within [-PETUNE_INPUT_LIMIT, PETUNE_INPUT_LIMIT]:
 * false for NaN (every comparison with NaN is false) and for +-Inf. */
static int petune_good(const petune_real_t *x, int size) {
  int r;
  for (r = 0; r < size; ++r)
    if (!(x[r] >= -PETUNE_INPUT_LIMIT && x[r] <= PETUNE_INPUT_LIMIT)) return 0;
  return 1;
}

static petune_status_t petune_reject(petune_controller_t *c, unsigned fault) {
  c->faults |= fault;
  ++c->rejected;
  return PETUNE_REJECTED;
}

/* A state set from outside (a broadcast, the leader, a PETM-A event): its
 * Kahan compensation (float) starts again; nothing in double. */
static void petune_restart(petune_controller_t *c, int offset, int count) {
#if PETUNE_REAL_BYTES == 4
  int r;
  for (r = 0; r < count; ++r) c->comp[offset + r] = 0.0;
#else
  (void)c;
  (void)offset;
  (void)count;
#endif
}

/* Sub-steps of an interval: max(1, ceil(dt / max_step - PETUNE_TIME_TOL)). */
static long petune_steps(petune_real_t dt) {
  const petune_real_t q = dt / petune_shared.max_step - PETUNE_TIME_TOL;
  long s = (long)q;
  if ((petune_real_t)s < q) ++s;
  return s < 1 ? 1 : s;
}

void petune_grid_init(petune_grid_t *g) {
  petune_real_t smallest = petune_shared.T;
  int i;
  for (i = 0; i < PETUNE_N_LOCAL; ++i) {
    if (petune_followers[i].Ts < smallest) smallest = petune_followers[i].Ts;
    g->p[i] = 0;
  }
  g->k = 0;
  g->now = 0.0;
  g->on_a = 1;
  g->tol = PETUNE_TIME_TOL * smallest;
}

petune_real_t petune_grid_next(petune_grid_t *g) {
  petune_real_t next = (petune_real_t)(g->k + 1) * petune_shared.T;
  int i;
  for (i = 0; i < PETUNE_N_LOCAL; ++i) {
    const petune_real_t ti = (petune_real_t)(g->p[i] + 1) * petune_followers[i].Ts;
    if (ti < next) next = ti;
  }
  g->on_a = petune_fabs((petune_real_t)(g->k + 1) * petune_shared.T - next) <= g->tol;
  if (g->on_a) ++g->k;
  for (i = 0; i < PETUNE_N_LOCAL; ++i) {
    if (petune_fabs((petune_real_t)(g->p[i] + 1) * petune_followers[i].Ts - next) <= g->tol) ++g->p[i];
  }
  g->now = next;
  return next;
}

int petune_grid_on_sensor(const petune_grid_t *g, int i) {
  return petune_fabs((petune_real_t)g->p[i] * petune_followers[i].Ts - g->now) <= g->tol;
}

/* omega = K x_hat + (U_hat - K X_hat) v_hat (eq:12-2); Z row-major
 * (n + m) x nv. */
static void petune_omega(const petune_follower_config_t *f, const petune_real_t *xh, const petune_real_t *vh,
                         const petune_real_t *Z, petune_real_t *omega) {
  int r, q, col;
  for (r = 0; r < f->m; ++r) {
    petune_real_t a = 0.0, b = 0.0;
    for (q = 0; q < f->n; ++q) a += f->K[r][q] * xh[q];
    for (col = 0; col < NV; ++col) {
      petune_real_t g = 0.0;
      for (q = 0; q < f->n; ++q) g += f->K[r][q] * Z[q * NV + col];
      g = Z[(f->n + r) * NV + col] - g;
      b += g * vh[col];
    }
    omega[r] = a + b;
  }
}

/* psi = sigma Fm v_bar - rho F v_bar - y_m (eq:12). */
static void petune_psi(const petune_follower_config_t *f, const petune_real_t *y_m, const petune_real_t *vb,
                       petune_real_t *psi) {
  int r, j;
  for (r = 0; r < f->ny; ++r) {
    petune_real_t p = -y_m[r];
    if (f->sigma != 0.0) {
      petune_real_t s = 0.0;
      for (j = 0; j < NV; ++j) s += f->Fm[r][j] * vb[j];
      p += f->sigma * s;
    }
    if (f->rho != 0.0) {
      petune_real_t s = 0.0;
      for (j = 0; j < NV; ++j) s += f->F[r][j] * vb[j];
      p -= f->rho * s;
    }
    psi[r] = p;
  }
}

static petune_real_t petune_distance(const petune_real_t *a, const petune_real_t *b, int size) {
  petune_real_t s = 0.0;
  int r;
  for (r = 0; r < size; ++r) s += (a[r] - b[r]) * (a[r] - b[r]);
  return sqrt(s);
}

/* The derivative k of the controller's states at the stage point `in`;
 * u_out (may be NULL) receives the input u_i at that point. */
static void petune_rhs(const petune_controller_t *c, const petune_real_t *in, petune_real_t *k, petune_real_t *u_out) {
  const petune_follower_config_t *f = c->cfg;
  const int n = f->n, m = f->m, nr = f->n + f->ne, nz = f->n + f->m;
  const petune_real_t *xh = in, *vh = in + c->o_vh, *vb = in + c->o_vb, *Z = in + c->o_Z;
  const petune_real_t *Sh = in + c->o_Sh, *nb = in + c->o_nb, *v = in + c->o_v;
  /* R zeroed: -O3 cannot see that the rows read (r < n) are the rows set */
  petune_real_t R[PETUNE_R_MAX][NV] = {{0.0}}, omega[PETUNE_M_MAX];
  const petune_real_t *u, *u_obs;
  int r, j, q, col;
  for (r = 0; r < NV; ++r) {
    petune_real_t s = 0.0, w = 0.0, coupling = (-f->degree) * vb[r];
    for (j = 0; j < NV; ++j) s += c->S_b[r][j] * vb[j];
    k[c->o_vb + r] = s; /* eq:7-2-1: v_bar_i' = S_hat_i(t_i) v_bar_i */
    if (f->hears_leader) coupling += v[r];
    for (q = 0; q < f->n_in; ++q) coupling += nb[q * NV + r];
    for (j = 0; j < NV; ++j) w += c->S_b[r][j] * vh[j];
    /* eq:6-1: v_hat_i' = S_hat_i(t_i) v_hat_i + mu2 sum_j a_ij (v_bar_j - v_bar_i) */
    k[c->o_vh + r] = w + petune_shared.mu2 * coupling;
  }
  for (q = 0; q < f->n_in; ++q) { /* the in-neighbours' v_bar_j' = S_hat_j(t_j) v_bar_j */
    for (r = 0; r < NV; ++r) {
      petune_real_t s = 0.0;
      for (j = 0; j < NV; ++j) s += c->nb_S[q][r][j] * nb[q * NV + j];
      k[c->o_nb + q * NV + r] = s;
    }
  }
  if (f->hears_leader) { /* eq:1: the leader copy */
    for (r = 0; r < NV; ++r) {
      petune_real_t s = 0.0;
      for (j = 0; j < NV; ++j) s += petune_shared.S[r][j] * v[j];
      k[c->o_v + r] = s;
    }
  }
  /* eq:5 without Kronecker products: R = J Z S_hat - M Z - W and
   * Z' = -kappa (J^T R S_hat^T - M^T R) with J = [I 0; 0 0], M = [A B; C D],
   * W = [E; F] (eq:6: Z = col(X_hat, U_hat)). */
  for (r = 0; r < nr; ++r) {
    for (col = 0; col < NV; ++col) {
      petune_real_t s = 0.0;
      for (q = 0; q < nz; ++q) s += c->M[r][q] * Z[q * NV + col];
      R[r][col] = -s;
      if (r < n) {
        petune_real_t t = 0.0;
        for (j = 0; j < NV; ++j) t += Z[r * NV + j] * Sh[j * NV + col];
        R[r][col] += t;
      }
      R[r][col] -= c->W[r][col];
    }
  }
  for (r = 0; r < nz; ++r) {
    for (col = 0; col < NV; ++col) {
      petune_real_t s = 0.0;
      for (q = 0; q < nr; ++q) s += c->M[q][r] * R[q][col];
      if (r < n) {
        petune_real_t t = 0.0;
        for (j = 0; j < NV; ++j) t += R[r][j] * Sh[col * NV + j];
        s -= t;
      }
      k[c->o_Z + r * NV + col] = petune_shared.kappa * s;
    }
  }
  /* eq:12-2, eq:10 / eq:10-2 */
  petune_omega(f, xh, vh, Z, omega);
  u = PETUNE_PETM_C ? c->u_held : omega;
  u_obs = (PETUNE_PETM_C && PETUNE_OBSERVER_OMEGA) ? omega : u;
  /* eq:11: x_hat' = A x_hat + B u + E v_hat + (correction held since tau_p) */
  for (r = 0; r < n; ++r) {
    petune_real_t a = 0.0, b = 0.0, e = 0.0;
    for (q = 0; q < n; ++q) a += f->A[r][q] * xh[q];
    for (q = 0; q < m; ++q) b += f->B[r][q] * u_obs[q];
    for (j = 0; j < NV; ++j) e += f->E[r][j] * vh[j];
    k[r] = ((a + b) + e) + c->corr[r];
  }
  /* eq:5-1-1: S_hat_i' is constant between events */
  for (r = 0; r < NV; ++r)
    for (col = 0; col < NV; ++col) k[c->o_Sh + r * NV + col] = c->dS[r][col];
  if (u_out != NULL)
    for (q = 0; q < m; ++q) u_out[q] = u[q];
}

/* S_hat_i' = mu1 sum_j a_ij (S_hat_j(t_j) - S_hat_i(t_i)), S_hat_0 = S (eq:5-1-1). */
static void petune_slopes(petune_controller_t *c) {
  const petune_follower_config_t *f = c->cfg;
  int r, col, q;
  for (r = 0; r < NV; ++r) {
    for (col = 0; col < NV; ++col) {
      petune_real_t s = (-f->degree) * c->S_b[r][col];
      if (f->hears_leader) s += petune_shared.S[r][col];
      for (q = 0; q < f->n_in; ++q) s += c->nb_S[q][r][col];
      c->dS[r][col] = s * petune_shared.mu1;
    }
  }
}

petune_status_t petune_controller_init(petune_controller_t *c, int i, const petune_real_t *v0,
                                       petune_broadcast_t *msg) {
  const petune_follower_config_t *f = &petune_followers[i];
  const int n = f->n, m = f->m;
  /* a rejected v0: the leader copy starts at v_hat_i(0) (no leader coupling) */
  const int good_v0 = !f->hears_leader || petune_good(v0, NV);
  int r, q, col;
  c->index = i;
  c->cfg = f;
  c->t = 0.0;
  c->faults = 0u;
  c->rejected = 0ul;
  c->o_vh = n;
  c->o_vb = n + NV;
  c->o_Z = n + 2 * NV;
  c->o_Sh = c->o_Z + (n + m) * NV;
  c->o_nb = c->o_Sh + NV * NV;
  c->o_v = c->o_nb + f->n_in * NV;
  c->size = c->o_v + (f->hears_leader ? NV : 0);
  for (r = 0; r < PETUNE_STATE_MAX; ++r) c->y[r] = c->k[r] = c->acc[r] = c->pa[r] = c->pb[r] = 0.0;
#if PETUNE_REAL_BYTES == 4
  for (r = 0; r < PETUNE_STATE_MAX; ++r) c->comp[r] = 0.0;
#endif
  for (r = 0; r < n; ++r) c->y[r] = f->x_hat0[r];
  for (r = 0; r < NV; ++r) {
    c->y[c->o_vh + r] = f->v_hat0[r];
    c->y[c->o_vb + r] = f->v_hat0[r]; /* v_bar_i(0) = v_hat_i(0) */
    if (f->hears_leader) c->y[c->o_v + r] = good_v0 ? v0[r] : f->v_hat0[r];
    for (col = 0; col < NV; ++col) {
      c->y[c->o_Sh + r * NV + col] = f->S_hat0[r][col];
      c->S_b[r][col] = f->S_hat0[r][col];
      for (q = 0; q < PETUNE_IN_MAX; ++q) c->nb_S[q][r][col] = 0.0;
    }
  }
  /* block by block: the compiler then sees every index in range (-O3 -Warray-bounds) */
  for (col = 0; col < NV; ++col) {
    for (r = 0; r < n; ++r) c->y[c->o_Z + r * NV + col] = f->X_hat0[r][col];
    for (r = 0; r < m; ++r) c->y[c->o_Z + (n + r) * NV + col] = f->U_hat0[r][col];
  }
  for (r = 0; r < PETUNE_R_MAX; ++r) {
    for (q = 0; q < PETUNE_Z_MAX; ++q) c->M[r][q] = 0.0;
    for (col = 0; col < NV; ++col) c->W[r][col] = 0.0;
  }
  for (r = 0; r < n; ++r) { /* M = [A B; C D], W = [E; F] (eq:5) */
    for (q = 0; q < n; ++q) c->M[r][q] = f->A[r][q];
    for (q = 0; q < m; ++q) c->M[r][n + q] = f->B[r][q];
    for (col = 0; col < NV; ++col) c->W[r][col] = f->E[r][col];
  }
  for (r = 0; r < f->ne; ++r) {
    for (q = 0; q < n; ++q) c->M[n + r][q] = f->C[r][q];
    for (q = 0; q < m; ++q) c->M[n + r][n + q] = f->D[r][q];
    for (col = 0; col < NV; ++col) c->W[n + r][col] = f->F[r][col];
  }
  for (r = 0; r < PETUNE_N_MAX; ++r) c->corr[r] = 0.0;
  for (r = 0; r < PETUNE_NY_MAX; ++r) c->psi_held[r] = 0.0;
  for (r = 0; r < PETUNE_M_MAX; ++r) c->omega[r] = c->u_held[r] = 0.0;
  petune_omega(f, c->y, c->y + c->o_vh, c->y + c->o_Z, c->omega);
  for (r = 0; r < m; ++r) c->u_held[r] = c->omega[r]; /* PETM-C event at 0 */
  msg->from = f->id;
  for (r = 0; r < NV; ++r) {
    msg->v_hat[r] = c->y[c->o_vh + r];
    for (col = 0; col < NV; ++col) msg->S_hat[r][col] = c->S_b[r][col];
  }
  return good_v0 ? PETUNE_OK : petune_reject(c, PETUNE_FAULT_LEADER);
}

petune_status_t petune_controller_receive_a(petune_controller_t *c, const petune_broadcast_t *msg) {
  int q, r, col;
  for (q = 0; q < c->cfg->n_in; ++q) {
    if (c->cfg->in[q] != msg->from) continue;
    /* a rejected message is a lost one: S_hat_j(t_j), v_bar_j are kept */
    if (!petune_good(msg->v_hat, NV) || !petune_good(&msg->S_hat[0][0], NV * NV))
      return petune_reject(c, PETUNE_FAULT_BROADCAST);
    for (r = 0; r < NV; ++r) {
      c->y[c->o_nb + q * NV + r] = msg->v_hat[r]; /* v_bar_j(t_j) = v_hat_j(t_j) */
      for (col = 0; col < NV; ++col) c->nb_S[q][r][col] = msg->S_hat[r][col];
    }
    petune_restart(c, c->o_nb + q * NV, NV);
    return PETUNE_OK;
  }
  return PETUNE_NOT_IN_NEIGHBOUR;
}

petune_status_t petune_controller_set_leader(petune_controller_t *c, const petune_real_t *v) {
  int r;
  if (!c->cfg->hears_leader) return PETUNE_OK;
  /* a rejected v: the controller goes on with its own copy (v' = S v) */
  if (!petune_good(v, NV)) return petune_reject(c, PETUNE_FAULT_LEADER);
  for (r = 0; r < NV; ++r) c->y[c->o_v + r] = v[r];
  petune_restart(c, c->o_v, NV);
  return PETUNE_OK;
}

int petune_controller_advance(petune_controller_t *c, petune_real_t t_next,
                              petune_real_t (*u_stages)[PETUNE_M_MAX]) {
  const petune_real_t dt = t_next - c->t;
  long steps, s;
  petune_real_t h, a, h6;
  int q;
  if (!(dt > 0.0)) return -1;
  steps = petune_steps(dt);
  if (steps > PETUNE_MAX_SUBSTEPS) return -1;
  h = dt / (petune_real_t)steps;
  a = 0.5 * h;
  h6 = h / 6.0;
  petune_slopes(c);
  /* Classical RK4, y <- y + h/6 (k1 + 2 k2 + 2 k3 + k4); the held values
   * are constant on the whole interval. */
  for (s = 0; s < steps; ++s) {
    petune_rhs(c, c->y, c->k, u_stages ? u_stages[4 * s] : NULL);
    for (q = 0; q < c->size; ++q) {
      c->acc[q] = c->k[q];
      c->pa[q] = c->y[q] + a * c->k[q];
    }
    petune_rhs(c, c->pa, c->k, u_stages ? u_stages[4 * s + 1] : NULL);
    for (q = 0; q < c->size; ++q) {
      c->acc[q] = c->acc[q] + 2.0 * c->k[q];
      c->pb[q] = c->y[q] + a * c->k[q];
    }
    petune_rhs(c, c->pb, c->k, u_stages ? u_stages[4 * s + 2] : NULL);
    for (q = 0; q < c->size; ++q) {
      c->acc[q] = c->acc[q] + 2.0 * c->k[q];
      c->pa[q] = c->y[q] + h * c->k[q];
    }
    petune_rhs(c, c->pa, c->k, u_stages ? u_stages[4 * s + 3] : NULL);
#if PETUNE_REAL_BYTES == 4
    /* float: compensated (Kahan) summation of y + increment, so that the
     * states do not drift by a rounding per sub-step (docs/deploy.md,
     * "Single precision"); double adds as the simulator does */
    for (q = 0; q < c->size; ++q) {
      const petune_real_t inc = h6 * (c->acc[q] + c->k[q]) - c->comp[q];
      const petune_real_t sum = c->y[q] + inc;
      c->comp[q] = (sum - c->y[q]) - inc;
      c->y[q] = sum;
    }
#else
    for (q = 0; q < c->size; ++q) c->y[q] = c->y[q] + h6 * (c->acc[q] + c->k[q]);
#endif
  }
  c->t = t_next;
  petune_omega(c->cfg, c->y, c->y + c->o_vh, c->y + c->o_Z, c->omega);
  return (int)steps;
}

int petune_controller_petm_a(petune_controller_t *c, petune_real_t t, petune_broadcast_t *msg) {
  const petune_follower_config_t *f = c->cfg;
  petune_real_t *Sh = c->y + c->o_Sh, *vh = c->y + c->o_vh, *vb = c->y + c->o_vb;
  const petune_real_t dS = petune_distance(Sh, &c->S_b[0][0], NV * NV); /* Frobenius */
  const petune_real_t dv = petune_distance(vh, vb, NV);
  /* eq:9, eq:10-3 with the floors iota_S_bar, iota_v_bar (0: the paper's) */
  const petune_real_t thr_S = f->iota_S * exp(-f->gamma_S * t) + f->iota_S_bar;
  const petune_real_t thr_v = f->iota_v * exp(-f->gamma_v * t) + f->iota_v_bar;
  const int fire_S = dS > thr_S, fire_v = dv > thr_v;
  int r, col;
  if (!(PETUNE_TRIGGER_AND ? (fire_S && fire_v) : (fire_S || fire_v))) return 0;
  msg->from = f->id;
  for (r = 0; r < NV; ++r) {
    vb[r] = vh[r];
    msg->v_hat[r] = vh[r];
    for (col = 0; col < NV; ++col) msg->S_hat[r][col] = c->S_b[r][col] = Sh[r * NV + col];
  }
  petune_restart(c, c->o_vb, NV);
  return 1;
}

const petune_real_t *petune_controller_vbar(const petune_controller_t *c) { return c->y + c->o_vb; }

const petune_real_t *petune_controller_input(const petune_controller_t *c) {
  return PETUNE_PETM_C ? c->u_held : c->omega;
}

petune_status_t petune_controller_receive_b(petune_controller_t *c, const petune_real_t *msg) {
  int r;
  /* a rejected message is a lost one: psi_i(tau_q) is kept */
  if (!petune_good(msg, c->cfg->ny)) return petune_reject(c, PETUNE_FAULT_PETM_B);
  if (PETUNE_PETM_B_OUTPUT) {
    petune_psi(c->cfg, msg, c->y + c->o_vb, c->psi_held); /* eq:17-2-2 */
  } else {
    for (r = 0; r < c->cfg->ny; ++r) c->psi_held[r] = msg[r];
  }
  return PETUNE_OK;
}

unsigned petune_controller_faults(const petune_controller_t *c) { return c->faults; }
unsigned long petune_controller_rejected(const petune_controller_t *c) { return c->rejected; }
void petune_controller_clear_faults(petune_controller_t *c) {
  c->faults = 0u;
  c->rejected = 0ul;
}

/* The held correction of eq:11 at a sensor instant:
 * L (Cm x_hat + Dm u_obs + rho F v_bar + (1 - sigma) Fm v_bar + psi(tau_q)). */
static void petune_correction(petune_controller_t *c, const petune_real_t *u_obs) {
  const petune_follower_config_t *f = c->cfg;
  const petune_real_t *xh = c->y, *vb = c->y + c->o_vb;
  /* zeroed: the compiler cannot see that f->ny <= PETUNE_NY_MAX, and -Os
   * then warns "may be used uninitialized" */
  petune_real_t innovation[PETUNE_NY_MAX] = {0.0};
  int r, q;
  for (r = 0; r < f->ny; ++r) {
    petune_real_t a = 0.0, b = 0.0, value;
    for (q = 0; q < f->n; ++q) a += f->Cm[r][q] * xh[q];
    for (q = 0; q < f->m; ++q) b += f->Dm[r][q] * u_obs[q];
    value = a + b;
    if (f->rho != 0.0) {
      petune_real_t s = 0.0;
      for (q = 0; q < NV; ++q) s += f->F[r][q] * vb[q];
      value += f->rho * s;
    }
    if (f->sigma != 1.0) {
      petune_real_t s = 0.0;
      for (q = 0; q < NV; ++q) s += f->Fm[r][q] * vb[q];
      value += (1.0 - f->sigma) * s;
    }
    innovation[r] = value + c->psi_held[r];
  }
  for (r = 0; r < f->n; ++r) {
    petune_real_t s = 0.0;
    for (q = 0; q < f->ny; ++q) s += f->L[r][q] * innovation[q];
    c->corr[r] = s;
  }
}

void petune_controller_start(petune_controller_t *c) { petune_correction(c, c->omega); }

int petune_controller_sample(petune_controller_t *c, petune_real_t t, petune_real_t *omega_msg) {
  const petune_follower_config_t *f = c->cfg;
  const petune_real_t *u = PETUNE_PETM_C ? c->u_held : c->omega; /* left limit */
  int r;
  petune_correction(c, (PETUNE_PETM_C && PETUNE_OBSERVER_OMEGA) ? c->omega : u);
  if (!PETUNE_PETM_C) return 0;
  /* eq:26-1-1-1: send omega_i when it left the band around the held value */
  if (!(petune_distance(c->omega, c->u_held, f->m) >
        f->iota_omega * exp(-f->gamma_omega * t) + f->iota_omega_bar))
    return 0;
  for (r = 0; r < f->m; ++r) omega_msg[r] = c->u_held[r] = c->omega[r];
  return 1;
}

/* A sample the sensor cannot use: y_m, or v_bar for psi_i (PETM-B on psi). */
static int petune_sensor_reject(petune_sensor_t *s, const petune_real_t *y_m, const petune_real_t *v_bar) {
  unsigned fault = 0u;
  if (!petune_good(y_m, s->cfg->ny)) fault |= PETUNE_FAULT_MEASUREMENT;
  if (!PETUNE_PETM_B_OUTPUT && !petune_good(v_bar, NV)) fault |= PETUNE_FAULT_VBAR;
  if (fault == 0u) {
    s->in_a_row = 0ul;
    return 0;
  }
  s->faults |= fault;
  ++s->rejected;
  ++s->in_a_row;
  return 1;
}

int petune_sensor_init(petune_sensor_t *s, int i, const petune_real_t *y_m, const petune_real_t *v_bar,
                       petune_real_t *msg) {
  int r;
  s->index = i;
  s->cfg = &petune_followers[i];
  s->faults = 0u;
  s->rejected = s->in_a_row = 0ul;
  s->resync = 0;
  for (r = 0; r < PETUNE_NY_MAX; ++r) s->held[r] = 0.0;
  if (petune_sensor_reject(s, y_m, v_bar)) { /* nothing sent; the next good sample is */
    s->resync = 1;
    return 0;
  }
  if (PETUNE_PETM_B_OUTPUT) {
    for (r = 0; r < s->cfg->ny; ++r) s->held[r] = y_m[r];
  } else {
    petune_psi(s->cfg, y_m, v_bar, s->held);
  }
  for (r = 0; r < s->cfg->ny; ++r) msg[r] = s->held[r];
  return 1;
}

int petune_sensor_step(petune_sensor_t *s, petune_real_t t, const petune_real_t *y_m, const petune_real_t *v_bar,
                       petune_real_t *msg) {
  const petune_follower_config_t *f = s->cfg;
  const petune_real_t thr = f->iota_psi * exp(-f->gamma_psi * t) + f->iota_psi_bar;
  /* ny bounded where the compiler sees it (gcc -O3 warns of value[ny..] otherwise) */
  const int ny = f->ny < PETUNE_NY_MAX ? f->ny : PETUNE_NY_MAX;
  petune_real_t value[PETUNE_NY_MAX] = {0.0}; /* zeroed: as innovation */
  int r;
  if (petune_sensor_reject(s, y_m, v_bar)) return 0; /* held, as if not sampled */
  if (PETUNE_PETM_B_OUTPUT) { /* eq:17-2-2 */
    for (r = 0; r < ny; ++r) value[r] = y_m[r];
  } else { /* eq:17-2, eq:17-2-1 */
    petune_psi(f, y_m, v_bar, value);
  }
  if (!(s->resync || petune_distance(value, s->held, ny) > thr)) return 0;
  s->resync = 0;
  for (r = 0; r < ny; ++r) msg[r] = s->held[r] = value[r];
  return 1;
}

unsigned petune_sensor_faults(const petune_sensor_t *s) { return s->faults; }
unsigned long petune_sensor_rejected(const petune_sensor_t *s) { return s->rejected; }
unsigned long petune_sensor_rejected_in_a_row(const petune_sensor_t *s) { return s->in_a_row; }
void petune_sensor_clear_faults(petune_sensor_t *s) {
  s->faults = 0u;
  s->rejected = 0ul;
}

/* The wire format (petune_controller.h, "Messages on the wire"). */
static void petune_put_real(unsigned char *p, petune_real_t x) {
  PETUNE_UINT_REAL u;
  unsigned b;
  memcpy(&u, &x, sizeof u); /* the IEEE 754 bits; the bytes least significant first */
  for (b = 0; b < sizeof u; ++b) p[b] = (unsigned char)(u >> (8u * b));
}

static petune_real_t petune_get_real(const unsigned char *p) {
  PETUNE_UINT_REAL u = 0;
  petune_real_t x;
  unsigned b;
  for (b = 0; b < sizeof u; ++b) u |= (PETUNE_UINT_REAL)p[b] << (8u * b);
  memcpy(&x, &u, sizeof x);
  return x;
}

static size_t petune_pack(int kind, int from, unsigned long seq, const petune_real_t *a, int na,
                          const petune_real_t *b, int nb, unsigned char *buf) {
  const uint32_t s = (uint32_t)(seq & 0xFFFFFFFFul);
  int r;
  buf[0] = (unsigned char)kind;
  buf[1] = (unsigned char)PETUNE_REAL_BYTES;
  buf[2] = (unsigned char)((unsigned)from & 0xFFu);
  buf[3] = (unsigned char)(((unsigned)from >> 8u) & 0xFFu);
  buf[4] = (unsigned char)(s & 0xFFu);
  buf[5] = (unsigned char)((s >> 8u) & 0xFFu);
  buf[6] = (unsigned char)((s >> 16u) & 0xFFu);
  buf[7] = (unsigned char)((s >> 24u) & 0xFFu);
  for (r = 0; r < na; ++r) petune_put_real(buf + PETUNE_WIRE_HEADER + (size_t)r * PETUNE_REAL_BYTES, a[r]);
  for (r = 0; r < nb; ++r)
    petune_put_real(buf + PETUNE_WIRE_HEADER + (size_t)(na + r) * PETUNE_REAL_BYTES, b[r]);
  return PETUNE_WIRE_HEADER + (size_t)(na + nb) * PETUNE_REAL_BYTES;
}

/* The header of a message of `kind` with `count` values, or -1. */
static int petune_unpack_header(const unsigned char *buf, size_t len, int kind, int count,
                                int *from, unsigned long *seq) {
  if (buf == NULL || count < 0 ||
      len != PETUNE_WIRE_HEADER + (size_t)count * PETUNE_REAL_BYTES || buf[0] != kind ||
      buf[1] != PETUNE_REAL_BYTES)
    return -1;
  *from = (int)((unsigned)buf[2] | ((unsigned)buf[3] << 8u));
  if (seq != NULL)
    *seq = (unsigned long)buf[4] | ((unsigned long)buf[5] << 8u) | ((unsigned long)buf[6] << 16u) |
           ((unsigned long)buf[7] << 24u);
  return 0;
}

size_t petune_pack_broadcast(const petune_broadcast_t *msg, unsigned long seq, unsigned char *buf) {
  return petune_pack(PETUNE_KIND_BROADCAST, msg->from, seq, &msg->S_hat[0][0], NV * NV, msg->v_hat,
                     NV, buf);
}

petune_status_t petune_unpack_broadcast(const unsigned char *buf, size_t len,
                                        petune_broadcast_t *msg, unsigned long *seq) {
  int from, r;
  if (petune_unpack_header(buf, len, PETUNE_KIND_BROADCAST, NV * NV + NV, &from, seq) != 0)
    return PETUNE_MALFORMED;
  msg->from = from;
  for (r = 0; r < NV * NV; ++r)
    msg->S_hat[r / NV][r % NV] = petune_get_real(buf + PETUNE_WIRE_HEADER + (size_t)r * PETUNE_REAL_BYTES);
  for (r = 0; r < NV; ++r)
    msg->v_hat[r] = petune_get_real(buf + PETUNE_WIRE_HEADER + (size_t)(NV * NV + r) * PETUNE_REAL_BYTES);
  return PETUNE_OK;
}

static petune_status_t petune_unpack_values(const unsigned char *buf, size_t len, int kind, int count,
                                            int *from, unsigned long *seq, petune_real_t *values) {
  int r;
  if (petune_unpack_header(buf, len, kind, count, from, seq) != 0) return PETUNE_MALFORMED;
  for (r = 0; r < count; ++r)
    values[r] = petune_get_real(buf + PETUNE_WIRE_HEADER + (size_t)r * PETUNE_REAL_BYTES);
  return PETUNE_OK;
}

size_t petune_pack_sample(int from, unsigned long seq, const petune_real_t *values, int ny,
                          unsigned char *buf) {
  return petune_pack(PETUNE_KIND_SAMPLE, from, seq, values, ny, NULL, 0, buf);
}

petune_status_t petune_unpack_sample(const unsigned char *buf, size_t len, int ny, int *from,
                                     unsigned long *seq, petune_real_t *values) {
  return petune_unpack_values(buf, len, PETUNE_KIND_SAMPLE, ny, from, seq, values);
}

size_t petune_pack_input(int from, unsigned long seq, const petune_real_t *omega, int m,
                         unsigned char *buf) {
  return petune_pack(PETUNE_KIND_INPUT, from, seq, omega, m, NULL, 0, buf);
}

petune_status_t petune_unpack_input(const unsigned char *buf, size_t len, int m, int *from,
                                    unsigned long *seq, petune_real_t *omega) {
  return petune_unpack_values(buf, len, PETUNE_KIND_INPUT, m, from, seq, omega);
}
)C";

}  // namespace petune::codegen::internal
