// `petune design PROBLEM [--spec SPEC]`: a design from the theory alone (Ipopt).
#include "common.hpp"

namespace petune::cli {
void RegisterDesignCommand(CLI::App&, int*) {}
}  // namespace petune::cli
