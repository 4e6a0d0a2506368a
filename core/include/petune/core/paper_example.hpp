// The example of the paper's Section 4, as docs/design.md §1 fixes it. The same
// system ships as examples/paper/problem.json.
#pragma once

#include "petune/core/model.hpp"

namespace petune {

// Leader→1, 1→2, 1→3, 2→4, 3→4; the default design (μ1 = μ2 = 3, κ = 30,
// ι = 2, γ = 1, K = [−5 −5], L = [−5; −5], σ = ρ = 1, T = 𝒯 = 0.01), horizon 15 s.
Problem PaperExampleProblem();

}  // namespace petune
