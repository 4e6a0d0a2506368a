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
  double mu1, mu2, kappa; /* eq:5-1-1, eq:6-1, eq:5 */
  double T;               /* PETM-A sampling period [s] (eq:10-1) */
  double max_step;        /* largest RK4 sub-step [s] (simulation.max_step) */
  double S[PETUNE_NV][PETUNE_NV]; /* leader v' = S v (eq:1); S_0 = S in eq:5-1-1 */
} petune_shared_config_t;

/* Everything that runs on follower i (constants). */
typedef struct {
  int n, m, ne, ny;                  /* dim x_i, u_i, e_i, y_mi */
  int hears_leader;                  /* a_i0 = 1 */
  int n_in, in[PETUNE_IN_MAX];       /* in-neighbours j (a_ij = 1), 0-based, ascending */
  int n_out, out[PETUNE_N_FOLLOWERS];/* receivers of i's PETM-A broadcasts */
  double degree;                     /* sum_j a_ij + a_i0 */
  /* model (eq:2-1, eq:2, eq:2-2), used by eq:5 and eq:11 */
  double A[PETUNE_N_MAX][PETUNE_N_MAX], B[PETUNE_N_MAX][PETUNE_M_MAX];
  double C[PETUNE_NE_MAX][PETUNE_N_MAX], D[PETUNE_NE_MAX][PETUNE_M_MAX];
  double E[PETUNE_N_MAX][PETUNE_NV], F[PETUNE_NE_MAX][PETUNE_NV];
  double Cm[PETUNE_NY_MAX][PETUNE_N_MAX], Dm[PETUNE_NY_MAX][PETUNE_M_MAX];
  double Fm[PETUNE_NY_MAX][PETUNE_NV];
  /* design */
  double K[PETUNE_M_MAX][PETUNE_N_MAX];  /* eq:12-2 */
  double L[PETUNE_N_MAX][PETUNE_NY_MAX]; /* eq:11 */
  double sigma, rho;                     /* eq:11, eq:12 */
  double Ts;                             /* sensor / actuator period [s] (eq:16-1) */
  double iota_S, gamma_S, iota_v, gamma_v;      /* PETM-A (eq:26) */
  double iota_psi, gamma_psi, iota_psi_bar;     /* PETM-B (eq:17-2, eq:17-2-1) */
  double iota_omega, gamma_omega, iota_omega_bar; /* PETM-C (eq:26-1-1-1-1) */
  /* initial estimates (simulation.initial_estimates) */
  double S_hat0[PETUNE_NV][PETUNE_NV], v_hat0[PETUNE_NV];
  double X_hat0[PETUNE_N_MAX][PETUNE_NV], U_hat0[PETUNE_M_MAX][PETUNE_NV];
  double x_hat0[PETUNE_N_MAX];
} petune_follower_config_t;

extern const petune_shared_config_t petune_shared;
extern const petune_follower_config_t petune_followers[PETUNE_N_FOLLOWERS];

/* PETM-A message of follower `from`: S_hat_j(t_j), v_hat_j(t_j) (eq:26). */
typedef struct {
  int from;
  double S_hat[PETUNE_NV][PETUNE_NV];
  double v_hat[PETUNE_NV];
} petune_broadcast_t;

/* The controller of one follower: its continuous states in y (x_hat,
 * v_hat, v_bar, Z = col(X_hat, U_hat), S_hat, the extrapolations v_bar_j of
 * the in-neighbours' broadcasts and, when it hears the leader, a copy of v),
 * and the values held between events. Treat as opaque. */
typedef struct {
  int index;
  const petune_follower_config_t *cfg;
  double t; /* time of the states */
  double y[PETUNE_STATE_MAX];
  int o_vh, o_vb, o_Z, o_Sh, o_nb, o_v, size; /* offsets into y (x_hat at 0) */
  double S_b[PETUNE_NV][PETUNE_NV];  /* own last broadcast S_hat_i(t_i) */
  double dS[PETUNE_NV][PETUNE_NV];   /* S_hat_i' between events (eq:5-1-1) */
  double nb_S[PETUNE_IN_MAX][PETUNE_NV][PETUNE_NV]; /* S_hat_j(t_j) received */
  double corr[PETUNE_N_MAX];         /* observer correction held since tau_p (eq:11) */
  double psi_held[PETUNE_NY_MAX];    /* psi_i(tau_q) (PETM-B) */
  double u_held[PETUNE_M_MAX];       /* omega_i(s_m) (PETM-C, eq:10-2) */
  double omega[PETUNE_M_MAX];        /* omega_i(t) (eq:12-2) */
  double M[PETUNE_R_MAX][PETUNE_Z_MAX], W[PETUNE_R_MAX][PETUNE_NV]; /* eq:5 */
  double k[PETUNE_STATE_MAX], acc[PETUNE_STATE_MAX]; /* RK4 work */
  double pa[PETUNE_STATE_MAX], pb[PETUNE_STATE_MAX];
} petune_controller_t;

/* The sensor of one follower (PETM-B): the last transmitted value. */
typedef struct {
  int index;
  const petune_follower_config_t *cfg;
  double held[PETUNE_NY_MAX];
} petune_sensor_t;

/* The merged grid of all sampling instants: k T (PETM-A) and p Ts_i (the
 * sensors); instants within 1e-9 times the smallest period merge. */
typedef struct {
  long k, p[PETUNE_N_FOLLOWERS];
  double now, tol;
  int on_a; /* the current instant is a PETM-A instant */
} petune_grid_t;

void petune_grid_init(petune_grid_t *g);
/* Advances to the next instant and returns it (no end). */
double petune_grid_next(petune_grid_t *g);
/* Whether the current instant is one of follower i's sensor instants. */
int petune_grid_on_sensor(const petune_grid_t *g, int i);

/* t = 0, an event of every channel. Sets the estimates to their initial
 * values, v_bar_i = v_hat_i, u_i = omega_i(0); `v0` is the leader state
 * (read only when the follower hears the leader, may be NULL otherwise);
 * `msg` receives the broadcast to deliver to cfg->out[]. Then: deliver all
 * followers' broadcasts, sample the sensors (petune_sensor_init), deliver
 * their messages (petune_controller_receive_b) and call
 * petune_controller_start. */
void petune_controller_init(petune_controller_t *c, int i, const double *v0,
                            petune_broadcast_t *msg);
void petune_controller_start(petune_controller_t *c);
/* A PETM-A message of an in-neighbour. Returns 0, or -1 when msg->from is
 * not an in-neighbour of this follower. */
int petune_controller_receive_a(petune_controller_t *c, const petune_broadcast_t *msg);
/* Followers that hear the leader: the leader state measured at c->t (the
 * controller integrates v' = S v in between; optional). */
void petune_controller_set_leader(petune_controller_t *c, const double *v);
/* Integrates the controller from c->t to t_next, the next instant of the
 * merged grid, by classical RK4 in equal sub-steps of at most max_step (the
 * simulator's scheme). When u_stages is not NULL it receives the input u_i
 * at the 4 stages of every sub-step (row 4 s + r: stage r of sub-step s),
 * which is what the plant receives when PETM-C is off. Returns the number
 * of sub-steps, -1 when t_next <= c->t or more than PETUNE_MAX_SUBSTEPS. */
int petune_controller_advance(petune_controller_t *c, double t_next,
                              double (*u_stages)[PETUNE_M_MAX]);
/* At a PETM-A instant t (= c->t), before the sensors: returns 1 and fills
 * msg when follower i broadcasts (eq:26). */
int petune_controller_petm_a(petune_controller_t *c, double t, petune_broadcast_t *msg);
/* v_bar_i(t) (eq:7-2-1): what the sensor needs for psi_i (eq:12). */
const double *petune_controller_vbar(const petune_controller_t *c);
/* The input u_i applied now: omega_i(t), or the held value with PETM-C. */
const double *petune_controller_input(const petune_controller_t *c);
/* A PETM-B message of the sensor (psi_i, or y_mi with petm_b_signal
 * "output": the controller then forms psi_i with its v_bar_i). */
void petune_controller_receive_b(petune_controller_t *c, const double *msg);
/* At a sensor instant t (= c->t), after PETM-B: the observer correction of
 * eq:11 and, with PETM-C, its decision (eq:26-1-1-1). Returns 1 and fills
 * omega_msg (m values) when omega_i is sent to the actuator. */
int petune_controller_sample(petune_controller_t *c, double t, double *omega_msg);

/* The sensor: t = 0 (always transmits) and its instants p Ts_i (eq:26-1-1).
 * y_m is the measurement y_mi(t); v_bar is petune_controller_vbar() (NULL
 * with petm_b_signal "output"). Returns 1 and fills msg (ny values) when it
 * transmits. */
int petune_sensor_init(petune_sensor_t *s, int i, const double *y_m, const double *v_bar,
                       double *msg);
int petune_sensor_step(petune_sensor_t *s, double t, const double *y_m, const double *v_bar,
                       double *msg);

#endif /* PETUNE_CONTROLLER_H */
)C";

}  // namespace petune::codegen::internal
