// Private to petune::tuning: the design-independent parts of the generated
// C controller (export_c.cpp writes the constants around them).
#pragma once

namespace petune::codegen::internal {

// petune_controller.h after the generated dimension macros: types and the
// step functions' prototypes with their documentation.
extern const char kControllerHeaderBody[];
// petune_controller.c after the generated tables: the step functions.
extern const char kControllerSourceBody[];
// petune_example.c after the generated plant/leader tables: the closed loop.
extern const char kExampleBody[];

}  // namespace petune::codegen::internal
