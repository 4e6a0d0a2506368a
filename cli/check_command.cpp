// PLACEHOLDER (theory helper replaces this file)
#include "common.hpp"
namespace petune::cli {
void RegisterCheckCommand(CLI::App&, int*) {}
}  // namespace petune::cli
