// petune's public API in one include (docs/library.md): link petune::petune,
// which brings every library these headers name. The per-folder headers
// remain for code that needs only a part (a build with
// PETUNE_BUILD_TUNING=OFF has no tuning, hence no umbrella).
#pragma once

// The model, its validation and the paper's example; the simulator.
#include "petune/core/errors.hpp"
#include "petune/core/model.hpp"
#include "petune/core/paper_example.hpp"
#include "petune/core/simulator.hpp"
// Problem files, overrides, simulate's JSON; run outputs read back.
#include "petune/io/problem_io.hpp"
#include "petune/io/run_outputs.hpp"
// The theory: assumptions, bounds, Certify.
#include "petune/theory/theory.hpp"
// Metrics, units, the certificate's JSON, scenario sets and the robustness
// study.
#include "petune/objectives/certificate.hpp"
#include "petune/objectives/metrics.hpp"
#include "petune/objectives/robustness.hpp"
#include "petune/objectives/scenario_spec.hpp"
#include "petune/objectives/units.hpp"
// Tuning specs, Tune and RunPareto.
#include "petune/search/local_solves.hpp"
#include "petune/tuning/pareto.hpp"
#include "petune/tuning/spec.hpp"
#include "petune/tuning/tuner.hpp"
// A design from the theory alone (Ipopt) and the C code of a design.
#include "petune/codegen/c_export.hpp"
#include "petune/design/design.hpp"
