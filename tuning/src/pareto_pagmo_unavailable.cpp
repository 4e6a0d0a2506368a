// petune pareto's pagmo2 algorithms without pagmo2 (PETUNE_WITH_PAGMO=OFF):
// still in the table, they answer that the build lacks them (epsilon and
// random need no backend).
#include <string>

#include "pareto_search.hpp"
#include "petune/core/internal/unavailable.hpp"

namespace petune::tuning::internal {

void RunPagmoSearch(ParetoSearchContext& c) {
  throw UnavailableError("pareto.algorithm", "\"" + c.settings.algorithm +
                                                 "\" needs pagmo2: petune was built with "
                                                 "PETUNE_WITH_PAGMO=OFF (epsilon and random work)");
}

}  // namespace petune::tuning::internal
