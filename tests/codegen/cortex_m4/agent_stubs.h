/* The platform of docs/deploy.md's one-agent wiring, as stubs: enough to
 * compile and link that code for a Cortex-M4F and measure it
 * (scripts/cortex-m4-sizes.sh, tests/codegen/test_export_c.cpp). */
#ifndef AGENT_STUBS_H
#define AGENT_STUBS_H

#include <stddef.h>

#include "petune_controller.h"

typedef void (*radio_handler_t)(const unsigned char *bytes, size_t len);
void measure_leader(petune_real_t *v);
void measure_output(petune_real_t *y_m);
void actuate(const petune_real_t *u);
void radio_send(const unsigned char *bytes, size_t len);
void radio_receive_initial(radio_handler_t handler);
void radio_receive_pending(radio_handler_t handler);
void timer_at(petune_real_t t);
void start(void);
void on_instant(void);

#endif
