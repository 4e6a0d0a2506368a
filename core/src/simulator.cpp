// PLACEHOLDER
#include "petune/core/simulator.hpp"
