// Private to petune::codegen: the design-independent parts of the generated
// C controller (export_c.cpp writes the constants around them).
#pragma once

#include <string>

namespace petune::codegen::internal {

// petune_controller.h after the generated dimension macros: types and the
// step functions' prototypes with their documentation.
extern const char kControllerHeaderBody[];
// petune_controller.c after the generated tables: the step functions.
extern const char kControllerSourceBody[];
// petune_example.c after the generated plant/leader tables: the closed loop.
extern const char kExampleBody[];
// unit_K.c after its agent's library and plant table (PETUNE_UNIT names the
// unit's petune_unit_t): one agent with its plant on its own instants.
extern const char kUnitBody[];
// petune_units.h's petune_unit_t, with `real` the real type's C name.
std::string UnitsInterface(const std::string& real);
// petune_network.c after the units' table: the closed loop of the units.
extern const char kNetworkBody[];

}  // namespace petune::codegen::internal
