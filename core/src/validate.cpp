// PLACEHOLDER (io helper replaces this file)
#include "petune/core/model.hpp"
namespace petune {
std::vector<ValidationIssue> Validate(const Problem&) { return {}; }
}  // namespace petune
