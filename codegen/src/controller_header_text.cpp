// The design-independent C99 text of petune_controller.h after the generated
// dimension macros (see export_c_text.hpp): the types and the step
// functions, with the documentation a user of the generated code reads.
#include "controller_text.hpp"

namespace petune::codegen::internal {

const char kControllerHeaderBody[] = R"C(
/* Matrices are row-major [row][column], sized by the largest follower; the
 * actual sizes of follower i are petune_followers[i].n, m, ne, ny. */

/* Design-wide constants. */
typedef struct {
  petune_real_t mu1, mu2, kappa; /* eq:5-1-1, eq:6-1, eq:5 */
  petune_real_t T;               /* PETM-A sampling period [s] (eq:10-1) */
  petune_real_t max_step;        /* largest RK4 sub-step [s] (simulation.max_step) */
  petune_real_t S[PETUNE_NV][PETUNE_NV]; /* leader v' = S v (eq:1); S_0 = S in eq:5-1-1 */
} petune_shared_config_t;

/* Everything that runs on follower i (constants). */
typedef struct {
  int id;                            /* follower number in the network, 0-based (msg.from) */
  int n, m, ne, ny;                  /* dim x_i, u_i, e_i, y_mi */
  int hears_leader;                  /* a_i0 = 1 */
  int n_in, in[PETUNE_IN_MAX];       /* in-neighbours j (a_ij = 1): ids, ascending */
  int n_out, out[PETUNE_OUT_MAX];    /* receivers of i's PETM-A broadcasts: ids */
  petune_real_t degree;                     /* sum_j a_ij + a_i0 */
  /* model (eq:2-1, eq:2, eq:2-2), used by eq:5 and eq:11 */
  petune_real_t A[PETUNE_N_MAX][PETUNE_N_MAX], B[PETUNE_N_MAX][PETUNE_M_MAX];
  petune_real_t C[PETUNE_NE_MAX][PETUNE_N_MAX], D[PETUNE_NE_MAX][PETUNE_M_MAX];
  petune_real_t E[PETUNE_N_MAX][PETUNE_NV], F[PETUNE_NE_MAX][PETUNE_NV];
  petune_real_t Cm[PETUNE_NY_MAX][PETUNE_N_MAX], Dm[PETUNE_NY_MAX][PETUNE_M_MAX];
  petune_real_t Fm[PETUNE_NY_MAX][PETUNE_NV];
  /* design */
  petune_real_t K[PETUNE_M_MAX][PETUNE_N_MAX];  /* eq:12-2 */
  petune_real_t L[PETUNE_N_MAX][PETUNE_NY_MAX]; /* eq:11 */
  petune_real_t sigma, rho;                     /* eq:11, eq:12 */
  petune_real_t Ts;                             /* sensor / actuator period [s] (eq:16-1) */
  petune_real_t iota_S, gamma_S, iota_v, gamma_v;      /* PETM-A (eq:26, eq:9, eq:10-3) */
  petune_real_t iota_S_bar, iota_v_bar;                /* PETM-A floors (0: the paper's) */
  petune_real_t iota_psi, gamma_psi, iota_psi_bar;     /* PETM-B (eq:17-2, eq:17-2-1) */
  petune_real_t iota_omega, gamma_omega, iota_omega_bar; /* PETM-C (eq:26-1-1-1-1) */
  /* initial estimates (simulation.initial_estimates) */
  petune_real_t S_hat0[PETUNE_NV][PETUNE_NV], v_hat0[PETUNE_NV];
  petune_real_t X_hat0[PETUNE_N_MAX][PETUNE_NV], U_hat0[PETUNE_M_MAX][PETUNE_NV];
  petune_real_t x_hat0[PETUNE_N_MAX];
} petune_follower_config_t;

/* Bad input (docs/deploy.md, "Bad input"). Every value that enters from
 * outside is checked before it is used: the leader state (init,
 * set_leader), a PETM-A message (receive_a), a PETM-B message (receive_b),
 * the measurement y_mi and the v_bar given to the sensor (sensor_init,
 * sensor_step). One value that is NaN, +-Inf or of magnitude above
 * PETUNE_INPUT_LIMIT rejects the whole input, which then changes nothing:
 * the last good value is held, exactly as if the input had not arrived (a
 * lost message, a skipped sample; the leader copy goes on integrating
 * v' = S v). The call returns PETUNE_REJECTED (the sensor functions: 0,
 * nothing to send) and the agent records it: a sticky PETUNE_FAULT_* bit
 * and a count, read with petune_controller_faults / petune_sensor_faults
 * and cleared only by init and petune_controller_clear_faults /
 * petune_sensor_clear_faults. A sensor stuck at NaN is rejected at every
 * instant: petune_sensor_rejected_in_a_row() counts the samples since the
 * last good one, PETM-B sends nothing meanwhile, and the caller decides
 * when that is a failure. For finite inputs within the limit nothing
 * changes. The check is a comparison (-L <= x && x <= L, false for NaN):
 * do not compile with -ffast-math or -ffinite-math-only. */
#ifndef PETUNE_INPUT_LIMIT
#define PETUNE_INPUT_LIMIT PETUNE_DEFAULT_INPUT_LIMIT /* finite; -D to change */
#endif

typedef enum {
  PETUNE_OK = 0,                /* the input was used */
  PETUNE_NOT_IN_NEIGHBOUR = -1, /* receive_a: msg->from is not an in-neighbour (ignored) */
  PETUNE_REJECTED = -2,         /* bad input: ignored, the last good value held */
  PETUNE_MALFORMED = -3         /* unpack: not a message of this kind, size or real type */
} petune_status_t;

/* Fault bits: which input was rejected. */
#define PETUNE_FAULT_LEADER 0x1u      /* leader state v (init, set_leader) */
#define PETUNE_FAULT_BROADCAST 0x2u   /* PETM-A message S_hat_j, v_hat_j (receive_a) */
#define PETUNE_FAULT_PETM_B 0x4u      /* PETM-B message psi_i or y_mi (receive_b) */
#define PETUNE_FAULT_MEASUREMENT 0x8u /* y_mi at the sensor (sensor_init, sensor_step) */
#define PETUNE_FAULT_VBAR 0x10u       /* v_bar at the sensor (PETM-B on psi_i) */

extern const petune_shared_config_t petune_shared;
/* The followers this library runs: all of them (PETUNE_N_LOCAL =
 * PETUNE_N_FOLLOWERS, entry l is follower l + 1), or one agent's (export
 * --follower: PETUNE_N_LOCAL = 1, entry 0 is follower PETUNE_AGENT_ID + 1).
 * The `i` of petune_controller_init and petune_sensor_init is an entry. */
extern const petune_follower_config_t petune_followers[PETUNE_N_LOCAL];

/* PETM-A message of follower `from`: S_hat_j(t_j), v_hat_j(t_j) (eq:26). */
typedef struct {
  int from;
  petune_real_t S_hat[PETUNE_NV][PETUNE_NV];
  petune_real_t v_hat[PETUNE_NV];
} petune_broadcast_t;

/* The controller of one follower: its continuous states in y (x_hat,
 * v_hat, v_bar, Z = col(X_hat, U_hat), S_hat, the extrapolations v_bar_j of
 * the in-neighbours' broadcasts and, when it hears the leader, a copy of v),
 * and the values held between events. Treat as opaque. */
typedef struct {
  int index;
  const petune_follower_config_t *cfg;
  petune_real_t t; /* time of the states */
  petune_real_t y[PETUNE_STATE_MAX];
  int o_vh, o_vb, o_Z, o_Sh, o_nb, o_v, size; /* offsets into y (x_hat at 0) */
  petune_real_t S_b[PETUNE_NV][PETUNE_NV];  /* own last broadcast S_hat_i(t_i) */
  petune_real_t dS[PETUNE_NV][PETUNE_NV];   /* S_hat_i' between events (eq:5-1-1) */
  petune_real_t nb_S[PETUNE_IN_MAX][PETUNE_NV][PETUNE_NV]; /* S_hat_j(t_j) received */
  petune_real_t corr[PETUNE_N_MAX];         /* observer correction held since tau_p (eq:11) */
  petune_real_t psi_held[PETUNE_NY_MAX];    /* psi_i(tau_q) (PETM-B) */
  petune_real_t u_held[PETUNE_M_MAX];       /* omega_i(s_m) (PETM-C, eq:10-2) */
  petune_real_t omega[PETUNE_M_MAX];        /* omega_i(t) (eq:12-2) */
  petune_real_t M[PETUNE_R_MAX][PETUNE_Z_MAX], W[PETUNE_R_MAX][PETUNE_NV]; /* eq:5 */
  petune_real_t k[PETUNE_STATE_MAX], acc[PETUNE_STATE_MAX]; /* RK4 work */
#if PETUNE_REAL_BYTES == 4
  petune_real_t comp[PETUNE_STATE_MAX]; /* float: the RK4 update's lost low bits (Kahan) */
#endif
  petune_real_t pa[PETUNE_STATE_MAX], pb[PETUNE_STATE_MAX];
  unsigned faults;        /* PETUNE_FAULT_* rejected since the last clear */
  unsigned long rejected; /* inputs rejected since the last clear */
} petune_controller_t;

/* The sensor of one follower (PETM-B): the last transmitted value. */
typedef struct {
  int index;
  const petune_follower_config_t *cfg;
  petune_real_t held[PETUNE_NY_MAX];
  unsigned faults;                  /* PETUNE_FAULT_* rejected since the last clear */
  unsigned long rejected, in_a_row; /* samples rejected since the clear / since a good one */
  int resync; /* the t = 0 sample was rejected: the next good one is sent */
} petune_sensor_t;

/* The grid of the library's sampling instants: k T (PETM-A) and p Ts_i of
 * the sensors of its followers (an agent library: its own instants only);
 * instants within PETUNE_TIME_TOL times the smallest period merge. */
typedef struct {
  long k, p[PETUNE_N_LOCAL];
  petune_real_t now, tol;
  int on_a; /* the current instant is a PETM-A instant */
} petune_grid_t;

void petune_grid_init(petune_grid_t *g);
/* Advances to the next instant and returns it (no end). */
petune_real_t petune_grid_next(petune_grid_t *g);
/* Whether the current instant is one of follower i's sensor instants. */
int petune_grid_on_sensor(const petune_grid_t *g, int i);

/* t = 0, an event of every channel. Sets the estimates to their initial
 * values, v_bar_i = v_hat_i, u_i = omega_i(0); `v0` is the leader state
 * (read only when the follower hears the leader, may be NULL otherwise);
 * `msg` receives the broadcast to deliver to cfg->out[]. Then: deliver all
 * followers' broadcasts, sample the sensors (petune_sensor_init), deliver
 * their messages (petune_controller_receive_b) and call
 * petune_controller_start. Clears the faults. Returns PETUNE_OK, or
 * PETUNE_REJECTED for a bad v0: the leader copy then starts at v_hat_i(0)
 * until a good petune_controller_set_leader (msg is filled either way). */
petune_status_t petune_controller_init(petune_controller_t *c, int i, const petune_real_t *v0,
                                       petune_broadcast_t *msg);
void petune_controller_start(petune_controller_t *c);
/* A PETM-A message of an in-neighbour. Returns PETUNE_OK (0),
 * PETUNE_NOT_IN_NEIGHBOUR (-1) when msg->from is not an in-neighbour of this
 * follower, or PETUNE_REJECTED for a bad S_hat or v_hat (treated as lost). */
petune_status_t petune_controller_receive_a(petune_controller_t *c, const petune_broadcast_t *msg);
/* Followers that hear the leader: the leader state measured at c->t (the
 * controller integrates v' = S v in between; optional). PETUNE_OK (also
 * when the follower does not hear the leader: v is not read), or
 * PETUNE_REJECTED for a bad v (the copy is kept). */
petune_status_t petune_controller_set_leader(petune_controller_t *c, const petune_real_t *v);
/* Integrates the controller from c->t to t_next, the next instant of the
 * merged grid, by classical RK4 in equal sub-steps of at most max_step (the
 * simulator's scheme). When u_stages is not NULL it receives the input u_i
 * at the 4 stages of every sub-step (row 4 s + r: stage r of sub-step s),
 * which is what the plant receives when PETM-C is off. Returns the number
 * of sub-steps, -1 when t_next <= c->t or more than PETUNE_MAX_SUBSTEPS. */
int petune_controller_advance(petune_controller_t *c, petune_real_t t_next,
                              petune_real_t (*u_stages)[PETUNE_M_MAX]);
/* At a PETM-A instant t (= c->t), before the sensors: returns 1 and fills
 * msg when follower i broadcasts (eq:26). */
int petune_controller_petm_a(petune_controller_t *c, petune_real_t t, petune_broadcast_t *msg);
/* v_bar_i(t) (eq:7-2-1): what the sensor needs for psi_i (eq:12). */
const petune_real_t *petune_controller_vbar(const petune_controller_t *c);
/* The input u_i applied now: omega_i(t), or the held value with PETM-C. */
const petune_real_t *petune_controller_input(const petune_controller_t *c);
/* A PETM-B message of the sensor (psi_i, or y_mi with petm_b_signal
 * "output": the controller then forms psi_i with its v_bar_i). PETUNE_OK, or
 * PETUNE_REJECTED for a bad message (psi_i(tau_q) is kept). */
petune_status_t petune_controller_receive_b(petune_controller_t *c, const petune_real_t *msg);
/* At a sensor instant t (= c->t), after PETM-B: the observer correction of
 * eq:11 and, with PETM-C, its decision (eq:26-1-1-1). Returns 1 and fills
 * omega_msg (m values) when omega_i is sent to the actuator. */
int petune_controller_sample(petune_controller_t *c, petune_real_t t, petune_real_t *omega_msg);

/* The fault bits (PETUNE_FAULT_*) and the number of inputs rejected since
 * init or the last clear; the clear resets both. */
unsigned petune_controller_faults(const petune_controller_t *c);
unsigned long petune_controller_rejected(const petune_controller_t *c);
void petune_controller_clear_faults(petune_controller_t *c);

/* The sensor: t = 0 (transmits) and its instants p Ts_i (eq:26-1-1).
 * y_m is the measurement y_mi(t); v_bar is petune_controller_vbar() (NULL
 * with petm_b_signal "output"). Returns 1 and fills msg (ny values) when it
 * transmits. A bad y_m (or v_bar) is rejected: 0, msg untouched, the
 * sensor's fault bits and counts record it, the last sent value is kept; a
 * rejected t = 0 sample sends nothing and the next good sample is sent
 * whatever the threshold. So call receive_b only when they return 1. */
int petune_sensor_init(petune_sensor_t *s, int i, const petune_real_t *y_m, const petune_real_t *v_bar,
                       petune_real_t *msg);
int petune_sensor_step(petune_sensor_t *s, petune_real_t t, const petune_real_t *y_m, const petune_real_t *v_bar,
                       petune_real_t *msg);
/* The fault bits, the samples rejected since init or the last clear (the
 * clear resets these two), and the samples rejected since the last good one
 * (not reset by the clear: a sensor stuck at NaN keeps counting). */
unsigned petune_sensor_faults(const petune_sensor_t *s);
unsigned long petune_sensor_rejected(const petune_sensor_t *s);
unsigned long petune_sensor_rejected_in_a_row(const petune_sensor_t *s);
void petune_sensor_clear_faults(petune_sensor_t *s);

/* Messages on the wire (docs/deploy.md, "Messages on the wire"). Every
 * message is PETUNE_WIRE_HEADER bytes and then its values, little-endian,
 * whatever the host's byte order:
 *   byte 0     kind: PETUNE_KIND_BROADCAST (PETM-A), _SAMPLE (PETM-B), _INPUT (PETM-C)
 *   byte 1     bytes per value, PETUNE_REAL_BYTES (8: IEEE 754 binary64, 4: binary32)
 *   bytes 2-3  sender: follower id, 0-based (uint16)
 *   bytes 4-7  sequence number (uint32; the sender's count of the kind, wraps)
 *   bytes 8-   values, each an IEEE 754 number: broadcast S_hat_i row-major
 *              (NV * NV) then v_hat_i (NV); sample psi_i, or y_mi with
 *              petm_b_signal "output" (ny); input omega_i (m).
 * pack returns the bytes written (buf must hold them: the _BYTES macros).
 * unpack checks the kind, the value size and the length (`len` must be the
 * message's size exactly) and returns PETUNE_MALFORMED, changing nothing,
 * when one differs; values are copied bit for bit (a NaN is passed on, for
 * receive_a / receive_b to reject). */
#define PETUNE_WIRE_HEADER 8
#define PETUNE_KIND_BROADCAST 1
#define PETUNE_KIND_SAMPLE 2
#define PETUNE_KIND_INPUT 3
#define PETUNE_BROADCAST_BYTES (PETUNE_WIRE_HEADER + (PETUNE_NV * PETUNE_NV + PETUNE_NV) * PETUNE_REAL_BYTES)
#define PETUNE_SAMPLE_BYTES(ny) (PETUNE_WIRE_HEADER + (ny) * PETUNE_REAL_BYTES)
#define PETUNE_INPUT_BYTES(m) (PETUNE_WIRE_HEADER + (m) * PETUNE_REAL_BYTES)
#define PETUNE_SAMPLE_BYTES_MAX PETUNE_SAMPLE_BYTES(PETUNE_NY_MAX)
#define PETUNE_INPUT_BYTES_MAX PETUNE_INPUT_BYTES(PETUNE_M_MAX)

size_t petune_pack_broadcast(const petune_broadcast_t *msg, unsigned long seq, unsigned char *buf);
petune_status_t petune_unpack_broadcast(const unsigned char *buf, size_t len,
                                        petune_broadcast_t *msg, unsigned long *seq);
/* PETM-B: ny values of the sensor of follower `from`. */
size_t petune_pack_sample(int from, unsigned long seq, const petune_real_t *values, int ny,
                          unsigned char *buf);
petune_status_t petune_unpack_sample(const unsigned char *buf, size_t len, int ny, int *from,
                                     unsigned long *seq, petune_real_t *values);
/* PETM-C: m values omega_i of the controller of follower `from`. */
size_t petune_pack_input(int from, unsigned long seq, const petune_real_t *omega, int m,
                         unsigned char *buf);
petune_status_t petune_unpack_input(const unsigned char *buf, size_t len, int m, int *from,
                                    unsigned long *seq, petune_real_t *omega);

#endif /* PETUNE_CONTROLLER_H */
)C";

}  // namespace petune::codegen::internal
