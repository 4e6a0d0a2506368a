// PLACEHOLDER (tuning helper replaces this file)
#include "common.hpp"
namespace petune::cli {
void RegisterTuneCommand(CLI::App&, int*) {}
void RegisterDesignCommand(CLI::App&, int*) {}
}  // namespace petune::cli
