#include "common.hpp"
namespace petune::cli {
void RegisterSimulateCommand(CLI::App&, int*) {}
}  // namespace petune::cli
