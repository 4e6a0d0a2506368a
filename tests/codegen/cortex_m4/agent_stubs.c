/* Stub peripherals for docs/deploy.md's one-agent wiring (agent_stubs.h):
 * volatile sinks and sources, so that nothing is optimised away, and a main
 * that runs the agent for a few hundred instants. */
#include "agent_stubs.h"

static volatile petune_real_t sink, source = 0.5f;
static volatile unsigned char wire_sink;

void measure_leader(petune_real_t *v) {
  int r;
  for (r = 0; r < PETUNE_NV; ++r) v[r] = source;
}
void measure_output(petune_real_t *y_m) {
  int r;
  for (r = 0; r < PETUNE_NY_MAX; ++r) y_m[r] = source;
}
void actuate(const petune_real_t *u) { sink = u[0]; }
void radio_send(const unsigned char *bytes, size_t len) {
  size_t k;
  for (k = 0; k < len; ++k) wire_sink = bytes[k];
}
void radio_receive_initial(radio_handler_t handler) {
  static unsigned char none[PETUNE_BROADCAST_BYTES];
  handler(none, sizeof none); /* a malformed message: rejected */
}
void radio_receive_pending(radio_handler_t handler) { (void)handler; }
void timer_at(petune_real_t t) { sink = t; }

int main(void) {
  int k;
  start();
  for (k = 0; k < 300; ++k) on_instant();
  return 0;
}
