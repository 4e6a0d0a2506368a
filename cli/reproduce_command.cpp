#include "common.hpp"
namespace petune::cli {
void RegisterReproduceCommand(CLI::App&, int*) {}
}  // namespace petune::cli
