// The design-independent C99 text of petune_example.c (see
// export_c_text.hpp): a C model of the plants, the leader and the network
// that plays the simulator's role (core/src/simulator/simulate.cpp): the merged grid
// of sampling instants, PETM-A decisions of all agents first, then sensor
// sampling / PETM-B and PETM-C follower by follower, and RK4 of the plants
// and the leader on the same sub-steps as the controllers.
#include "controller_text.hpp"

namespace petune::codegen::internal {

const char kExampleBody[] = R"C(
static petune_controller_t ctrl[PETUNE_N_FOLLOWERS];
static petune_sensor_t sensor[PETUNE_N_FOLLOWERS];
static petune_real_t x[PETUNE_N_FOLLOWERS][PETUNE_N_MAX], v[PETUNE_NV];
static petune_real_t u_stages[PETUNE_N_FOLLOWERS][4 * PETUNE_MAX_SUBSTEPS][PETUNE_M_MAX];
/* The actuators: with PETM-C, the last omega_i received (eq:10-2). */
static petune_real_t actuator[PETUNE_N_FOLLOWERS][PETUNE_M_MAX];

/* The input plant i receives now: the actuator's held value with PETM-C,
 * else omega_i(t) (eq:10). */
static const petune_real_t *applied(int i) {
  return PETUNE_PETM_C ? actuator[i] : petune_controller_input(&ctrl[i]);
}

/* The stage input of plant i at stage r of sub-step s. */
static const petune_real_t *stage_input(int i, long s, int r) {
  return PETUNE_PETM_C ? actuator[i] : u_stages[i][4 * s + r];
}

/* e_i = C x + D u + F v and y_mi = Cm x + Dm u + Fm v (eq:2, eq:2-2). */
static void outputs(int i, const petune_real_t *u, petune_real_t *e, petune_real_t *ym) {
  const plant_t *p = &plant[i];
  int r, q;
  for (r = 0; r < p->ne; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->C[r][q] * x[i][q];
    for (q = 0; q < p->m; ++q) b += p->D[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->F[r][q] * v[q];
    e[r] = (a + b) + c;
  }
  for (r = 0; r < p->ny; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->Cm[r][q] * x[i][q];
    for (q = 0; q < p->m; ++q) b += p->Dm[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->Fm[r][q] * v[q];
    ym[r] = (a + b) + c;
  }
}

/* x' = A x + B u + E v (eq:2-1). */
static void plant_rhs(int i, const petune_real_t *xs, const petune_real_t *u, const petune_real_t *vs, petune_real_t *k) {
  const plant_t *p = &plant[i];
  int r, q;
  for (r = 0; r < p->n; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->A[r][q] * xs[q];
    for (q = 0; q < p->m; ++q) b += p->B[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->E[r][q] * vs[q];
    k[r] = (a + b) + c;
  }
}

/* v' = S v (eq:1). */
static void leader_rhs(const petune_real_t *vs, petune_real_t *k) {
  int r, q;
  for (r = 0; r < PETUNE_NV; ++r) {
    petune_real_t s = 0.0;
    for (q = 0; q < PETUNE_NV; ++q) s += leader_S[r][q] * vs[q];
    k[r] = s;
  }
}

/* The network: a PETM-A broadcast reaches every out-neighbour at once. */
static void deliver(const petune_broadcast_t *msg) {
  const petune_follower_config_t *f = &petune_followers[msg->from];
  int q;
  for (q = 0; q < f->n_out; ++q) petune_controller_receive_a(&ctrl[f->out[q]], msg);
}

/* One RK4 sub-step of the leader and the plants, with the controllers'
 * inputs at the 4 stages of sub-step s (the simulator's stacked RK4). */
static void plant_step(long s, petune_real_t h) {
  static petune_real_t kv[PETUNE_NV], av[PETUNE_NV], pv[PETUNE_NV], qv[PETUNE_NV];
  static petune_real_t kx[PETUNE_N_MAX], ax[PETUNE_N_FOLLOWERS][PETUNE_N_MAX];
  static petune_real_t px[PETUNE_N_FOLLOWERS][PETUNE_N_MAX], qx[PETUNE_N_FOLLOWERS][PETUNE_N_MAX];
  const petune_real_t a = 0.5 * h, h6 = h / 6.0;
  int i, r;
  /* k1 at y */
  leader_rhs(v, kv);
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    plant_rhs(i, x[i], stage_input(i, s, 0), v, kx);
    for (r = 0; r < plant[i].n; ++r) { ax[i][r] = kx[r]; px[i][r] = x[i][r] + a * kx[r]; }
  }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = kv[r]; pv[r] = v[r] + a * kv[r]; }
  /* k2 at y + (h/2) k1 */
  leader_rhs(pv, kv);
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    plant_rhs(i, px[i], stage_input(i, s, 1), pv, kx);
    for (r = 0; r < plant[i].n; ++r) { ax[i][r] = ax[i][r] + 2.0 * kx[r]; qx[i][r] = x[i][r] + a * kx[r]; }
  }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = av[r] + 2.0 * kv[r]; qv[r] = v[r] + a * kv[r]; }
  /* k3 at y + (h/2) k2 */
  leader_rhs(qv, kv);
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    plant_rhs(i, qx[i], stage_input(i, s, 2), qv, kx);
    for (r = 0; r < plant[i].n; ++r) { ax[i][r] = ax[i][r] + 2.0 * kx[r]; px[i][r] = x[i][r] + h * kx[r]; }
  }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = av[r] + 2.0 * kv[r]; pv[r] = v[r] + h * kv[r]; }
  /* k4 at y + h k3 */
  leader_rhs(pv, kv);
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    plant_rhs(i, px[i], stage_input(i, s, 3), pv, kx);
    for (r = 0; r < plant[i].n; ++r) x[i][r] = x[i][r] + h6 * (ax[i][r] + kx[r]);
  }
  for (r = 0; r < PETUNE_NV; ++r) v[r] = v[r] + h6 * (av[r] + kv[r]);
}

static void print_errors(petune_real_t t) {
  petune_real_t e[PETUNE_NE_MAX], ym[PETUNE_NY_MAX];
  int i, r;
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    outputs(i, applied(i), e, ym);
    printf("e %.17g %d", (double)t, i + 1);
    for (r = 0; r < plant[i].ne; ++r) printf(" %.17g", (double)e[r]);
    printf("\n");
  }
}

/* Prints "A|B|C FOLLOWER TIME" for every trigger at t > 0 and
 * "e TIME FOLLOWER e_i..." at every instant of the merged grid, and at the
 * end a "fault" line for every follower that rejected an input. */
int main(void) {
  petune_broadcast_t msg[PETUNE_N_FOLLOWERS];
  petune_real_t e[PETUNE_NE_MAX], ym[PETUNE_NY_MAX], psi[PETUNE_NY_MAX], omega[PETUNE_M_MAX];
  int fire[PETUNE_N_FOLLOWERS];
  petune_grid_t grid;
  petune_real_t t = 0.0;
  int i, r;
  for (r = 0; r < PETUNE_NV; ++r) v[r] = leader_v0[r];
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i)
    for (r = 0; r < plant[i].n; ++r) x[i][r] = plant[i].x0[r];
  /* t = 0: an event of every channel */
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    petune_controller_init(&ctrl[i], i, v, &msg[i]);
    for (r = 0; r < plant[i].m; ++r) actuator[i][r] = petune_controller_input(&ctrl[i])[r];
  }
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) deliver(&msg[i]);
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    outputs(i, applied(i), e, ym);
    if (petune_sensor_init(&sensor[i], i, ym, petune_controller_vbar(&ctrl[i]), psi))
      petune_controller_receive_b(&ctrl[i], psi);
    petune_controller_start(&ctrl[i]);
  }
  print_errors(0.0);
  petune_grid_init(&grid);
  for (;;) {
    const petune_real_t t_next = petune_grid_next(&grid);
    long steps = 0, s;
    if (t_next > PETUNE_HORIZON + grid.tol) break;
    /* between the instants: the controllers, then the plants and the leader */
    for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
      petune_controller_set_leader(&ctrl[i], v);
      steps = petune_controller_advance(&ctrl[i], t_next, u_stages[i]);
      if (steps < 1) return 1;
    }
    for (s = 0; s < steps; ++s) plant_step(s, (t_next - t) / (petune_real_t)steps);
    t = t_next;
    /* 1) PETM-A: decisions of all agents, then the broadcasts */
    if (grid.on_a) {
      for (i = 0; i < PETUNE_N_FOLLOWERS; ++i)
        fire[i] = petune_controller_petm_a(&ctrl[i], t, &msg[i]);
      for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
        if (!fire[i]) continue;
        deliver(&msg[i]);
        printf("A %d %.17g\n", i + 1, (double)t);
      }
    }
    /* 2) sensor sampling and PETM-B, then PETM-C, follower by follower */
    for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
      if (!petune_grid_on_sensor(&grid, i)) continue;
      outputs(i, applied(i), e, ym); /* the input held before the instant */
      if (petune_sensor_step(&sensor[i], t, ym,
                             PETUNE_PETM_B_OUTPUT ? NULL : petune_controller_vbar(&ctrl[i]), psi)) {
        petune_controller_receive_b(&ctrl[i], psi);
        printf("B %d %.17g\n", i + 1, (double)t);
      }
      if (petune_controller_sample(&ctrl[i], t, omega)) { /* PETM-C: to the actuator */
        for (r = 0; r < plant[i].m; ++r) actuator[i][r] = omega[r];
        printf("C %d %.17g\n", i + 1, (double)t);
      }
    }
    print_errors(t);
  }
  /* Rejected inputs (bad measurements or messages): "fault FOLLOWER
   * controller BITS COUNT sensor BITS COUNT", exit status 2. */
  r = 0;
  for (i = 0; i < PETUNE_N_FOLLOWERS; ++i) {
    if (!petune_controller_faults(&ctrl[i]) && !petune_sensor_faults(&sensor[i])) continue;
    printf("fault %d controller 0x%x %lu sensor 0x%x %lu\n", i + 1,
           petune_controller_faults(&ctrl[i]), petune_controller_rejected(&ctrl[i]),
           petune_sensor_faults(&sensor[i]), petune_sensor_rejected(&sensor[i]));
    r = 2;
  }
  return r;
}
)C";

}  // namespace petune::codegen::internal
