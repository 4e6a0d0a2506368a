// The design-independent C99 text of `export --format c --follower all`
// (see controller_text.hpp): an agent unit (one agent's library, its plant
// and its own copy of the leader, all on the agent's own instants) and the
// network program that composes the units, which exchange only packed
// messages (petune_pack_* / petune_unpack_*).
#include "controller_text.hpp"

namespace petune::codegen::internal {

std::string UnitsInterface(const std::string& real) {
  return R"C(/* One agent unit. Times are the unit's own instants (k T and p Ts_i). */
typedef struct {
  int id; /* follower id, 0-based */
  /* t = 0: the controller's initialisation; writes its first PETM-A broadcast */
  size_t (*init)(unsigned char *broadcast);
  /* a PETM-A message of any agent: petune_status_t of receive_a (or unpack) */
  int (*receive)(const unsigned char *message, size_t len);
  /* after the t = 0 broadcasts: the first sample, PETM-B, controller start */
  void (*start)(void);
  /* the unit's next instant (and it becomes the current one) */
  )C" + real + R"C( (*next)(void);
  /* integrates the controller, the plant and the leader copy to the current instant */
  int (*advance)(void);
  /* at a PETM-A instant: 1 and the packed broadcast when the agent fires */
  int (*petm_a)(unsigned char *broadcast, size_t *len);
  /* the sensor's instant: PETM-B and PETM-C (packed, unpacked), printed */
  void (*sample)(void);
  /* prints "e TIME ID e_i..." and returns whether the unit rejected an input */
  void (*print_errors)(void);
  int (*faults)(void);
} petune_unit_t;
)C";
}

const char kUnitBody[] = R"C(
#define ME 0 /* the one entry of petune_followers[] */

static petune_controller_t ctrl;
static petune_sensor_t sensor;
static petune_grid_t grid;
static petune_real_t x[PETUNE_N_MAX], v[PETUNE_NV], t_prev;
static petune_real_t u_stages[4 * PETUNE_MAX_SUBSTEPS][PETUNE_M_MAX];
static petune_real_t actuator[PETUNE_M_MAX]; /* PETM-C: the last omega_i received */
static unsigned long seq_a, seq_b, seq_c; /* the messages sent, per kind */

static const petune_real_t *applied(void) {
  return PETUNE_PETM_C ? actuator : petune_controller_input(&ctrl);
}

static const petune_real_t *stage_input(long s, int r) {
  return PETUNE_PETM_C ? actuator : u_stages[4 * s + r];
}

/* e_i = C x + D u + F v and y_mi = Cm x + Dm u + Fm v (eq:2, eq:2-2). */
static void outputs(const petune_real_t *u, petune_real_t *e, petune_real_t *ym) {
  const plant_t *p = &plant[0];
  int r, q;
  for (r = 0; r < p->ne; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->C[r][q] * x[q];
    for (q = 0; q < p->m; ++q) b += p->D[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->F[r][q] * v[q];
    e[r] = (a + b) + c;
  }
  for (r = 0; r < p->ny; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->Cm[r][q] * x[q];
    for (q = 0; q < p->m; ++q) b += p->Dm[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->Fm[r][q] * v[q];
    ym[r] = (a + b) + c;
  }
}

/* x' = A x + B u + E v (eq:2-1) and v' = S v (eq:1). */
static void plant_rhs(const petune_real_t *xs, const petune_real_t *u, const petune_real_t *vs,
                      petune_real_t *kx, petune_real_t *kv) {
  const plant_t *p = &plant[0];
  int r, q;
  for (r = 0; r < PETUNE_NV; ++r) {
    petune_real_t s = 0.0;
    for (q = 0; q < PETUNE_NV; ++q) s += leader_S[r][q] * vs[q];
    kv[r] = s;
  }
  for (r = 0; r < p->n; ++r) {
    petune_real_t a = 0.0, b = 0.0, c = 0.0;
    for (q = 0; q < p->n; ++q) a += p->A[r][q] * xs[q];
    for (q = 0; q < p->m; ++q) b += p->B[r][q] * u[q];
    for (q = 0; q < PETUNE_NV; ++q) c += p->E[r][q] * vs[q];
    kx[r] = (a + b) + c;
  }
}

/* One RK4 sub-step of the plant and the leader copy (the simulator's scheme). */
static void plant_step(long s, petune_real_t h) {
  petune_real_t kx[PETUNE_N_MAX], ax[PETUNE_N_MAX], px[PETUNE_N_MAX], qx[PETUNE_N_MAX];
  petune_real_t kv[PETUNE_NV], av[PETUNE_NV], pv[PETUNE_NV], qv[PETUNE_NV];
  const petune_real_t a = 0.5 * h, h6 = h / 6.0;
  const int n = plant[0].n;
  int r;
  plant_rhs(x, stage_input(s, 0), v, kx, kv);
  for (r = 0; r < n; ++r) { ax[r] = kx[r]; px[r] = x[r] + a * kx[r]; }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = kv[r]; pv[r] = v[r] + a * kv[r]; }
  plant_rhs(px, stage_input(s, 1), pv, kx, kv);
  for (r = 0; r < n; ++r) { ax[r] = ax[r] + 2.0 * kx[r]; qx[r] = x[r] + a * kx[r]; }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = av[r] + 2.0 * kv[r]; qv[r] = v[r] + a * kv[r]; }
  plant_rhs(qx, stage_input(s, 2), qv, kx, kv);
  for (r = 0; r < n; ++r) { ax[r] = ax[r] + 2.0 * kx[r]; px[r] = x[r] + h * kx[r]; }
  for (r = 0; r < PETUNE_NV; ++r) { av[r] = av[r] + 2.0 * kv[r]; pv[r] = v[r] + h * kv[r]; }
  plant_rhs(px, stage_input(s, 3), pv, kx, kv);
  for (r = 0; r < n; ++r) x[r] = x[r] + h6 * (ax[r] + kx[r]);
  for (r = 0; r < PETUNE_NV; ++r) v[r] = v[r] + h6 * (av[r] + kv[r]);
}

static size_t unit_init(unsigned char *broadcast) {
  petune_broadcast_t msg;
  int r;
  for (r = 0; r < PETUNE_NV; ++r) v[r] = leader_v0[r];
  for (r = 0; r < plant[0].n; ++r) x[r] = plant[0].x0[r];
  t_prev = 0.0;
  seq_a = seq_b = seq_c = 0ul;
  petune_controller_init(&ctrl, ME, v, &msg);
  for (r = 0; r < plant[0].m; ++r) actuator[r] = petune_controller_input(&ctrl)[r];
  return petune_pack_broadcast(&msg, seq_a++, broadcast);
}

static int unit_receive(const unsigned char *message, size_t len) {
  petune_broadcast_t msg;
  const petune_status_t st = petune_unpack_broadcast(message, len, &msg, NULL);
  return st != PETUNE_OK ? (int)st : (int)petune_controller_receive_a(&ctrl, &msg);
}

/* A PETM-B message from the sensor to the controller, through the wire format. */
static void send_sample(const petune_real_t *psi) {
  unsigned char wire[PETUNE_SAMPLE_BYTES_MAX];
  petune_real_t got[PETUNE_NY_MAX];
  int from;
  const size_t len = petune_pack_sample(petune_followers[ME].id, seq_b++, psi, plant[0].ny, wire);
  if (petune_unpack_sample(wire, len, plant[0].ny, &from, NULL, got) == PETUNE_OK)
    petune_controller_receive_b(&ctrl, got);
}

static void unit_start(void) {
  petune_real_t e[PETUNE_NE_MAX], ym[PETUNE_NY_MAX], psi[PETUNE_NY_MAX];
  outputs(applied(), e, ym);
  if (petune_sensor_init(&sensor, ME, ym, petune_controller_vbar(&ctrl), psi)) send_sample(psi);
  petune_controller_start(&ctrl);
  petune_grid_init(&grid);
}

static petune_real_t unit_next(void) { return petune_grid_next(&grid); }

static int unit_advance(void) {
  const petune_real_t t = grid.now;
  long steps, s;
  petune_controller_set_leader(&ctrl, v);
  steps = petune_controller_advance(&ctrl, t, u_stages);
  if (steps < 1) return 0;
  for (s = 0; s < steps; ++s) plant_step(s, (t - t_prev) / (petune_real_t)steps);
  t_prev = t;
  return 1;
}

static int unit_petm_a(unsigned char *broadcast, size_t *len) {
  petune_broadcast_t msg;
  if (!grid.on_a || !petune_controller_petm_a(&ctrl, grid.now, &msg)) return 0;
  *len = petune_pack_broadcast(&msg, seq_a++, broadcast);
  return 1;
}

static void unit_sample(void) {
  petune_real_t e[PETUNE_NE_MAX], ym[PETUNE_NY_MAX], psi[PETUNE_NY_MAX], omega[PETUNE_M_MAX];
  const petune_real_t t = grid.now;
  const int id = petune_followers[ME].id;
  if (!petune_grid_on_sensor(&grid, ME)) return;
  outputs(applied(), e, ym); /* the input held before the instant */
  if (petune_sensor_step(&sensor, t, ym,
                         PETUNE_PETM_B_OUTPUT ? NULL : petune_controller_vbar(&ctrl), psi)) {
    send_sample(psi);
    printf("B %d %.17g\n", id + 1, (double)t);
  }
  if (petune_controller_sample(&ctrl, t, omega)) { /* PETM-C: to the actuator, on the wire */
    unsigned char wire[PETUNE_INPUT_BYTES_MAX];
    int from;
    const size_t len = petune_pack_input(id, seq_c++, omega, plant[0].m, wire);
    petune_unpack_input(wire, len, plant[0].m, &from, NULL, actuator);
    printf("C %d %.17g\n", id + 1, (double)t);
  }
}

static void unit_print_errors(void) {
  petune_real_t e[PETUNE_NE_MAX], ym[PETUNE_NY_MAX];
  int r;
  outputs(applied(), e, ym);
  printf("e %.17g %d", (double)grid.now, petune_followers[ME].id + 1);
  for (r = 0; r < plant[0].ne; ++r) printf(" %.17g", (double)e[r]);
  printf("\n");
}

static int unit_faults(void) {
  return petune_controller_faults(&ctrl) != 0u || petune_sensor_faults(&sensor) != 0u;
}

const petune_unit_t PETUNE_UNIT = {PETUNE_AGENT_ID, unit_init,        unit_receive,
                                   unit_start,      unit_next,        unit_advance,
                                   unit_petm_a,     unit_sample,      unit_print_errors,
                                   unit_faults};
)C";

const char kNetworkBody[] = R"C(
/* Prints "A|B|C FOLLOWER TIME" for every trigger at t > 0 and "e TIME
 * FOLLOWER e_i..." for every unit at each of its instants (as
 * petune_example.c). The units' instants are their own: at a time t only
 * the units with an instant at t act. Exit status 2 when a unit rejected an
 * input, 1 when one could not advance. */
int main(void) {
  static unsigned char wire[N_UNITS][PETUNE_UNIT_BYTES_MAX];
  size_t len[N_UNITS];
  double at[N_UNITS]; /* each unit's next instant */
  int active[N_UNITS], fire[N_UNITS];
  int u, w, status = 0;
  /* t = 0: every unit's first broadcast reaches every other unit (a unit
   * ignores what is not from an in-neighbour, PETUNE_NOT_IN_NEIGHBOUR) */
  for (u = 0; u < N_UNITS; ++u) len[u] = units[u]->init(wire[u]);
  for (u = 0; u < N_UNITS; ++u)
    for (w = 0; w < N_UNITS; ++w)
      if (w != u) units[w]->receive(wire[u], len[u]);
  for (u = 0; u < N_UNITS; ++u) {
    units[u]->start();
    units[u]->print_errors();
    at[u] = (double)units[u]->next();
  }
  for (;;) {
    double t = at[0];
    for (u = 1; u < N_UNITS; ++u)
      if (at[u] < t) t = at[u];
    if (t > HORIZON * (1.0 + 1e-9)) break;
    for (u = 0; u < N_UNITS; ++u) {
      active[u] = at[u] <= t * (1.0 + 1e-9);
      if (active[u] && !units[u]->advance()) return 1;
    }
    /* 1) PETM-A: every agent decides, then the broadcasts go out */
    for (u = 0; u < N_UNITS; ++u) fire[u] = active[u] && units[u]->petm_a(wire[u], &len[u]);
    for (u = 0; u < N_UNITS; ++u) {
      if (!fire[u]) continue;
      for (w = 0; w < N_UNITS; ++w)
        if (w != u) units[w]->receive(wire[u], len[u]);
      printf("A %d %.17g\n", units[u]->id + 1, at[u]);
    }
    /* 2) sensors, PETM-B, PETM-C, unit by unit */
    for (u = 0; u < N_UNITS; ++u)
      if (active[u]) units[u]->sample();
    for (u = 0; u < N_UNITS; ++u) {
      if (!active[u]) continue;
      units[u]->print_errors();
      at[u] = (double)units[u]->next();
    }
  }
  for (u = 0; u < N_UNITS; ++u)
    if (units[u]->faults()) {
      printf("fault %d\n", units[u]->id + 1);
      status = 2;
    }
  return status;
}
)C";

}  // namespace petune::codegen::internal
