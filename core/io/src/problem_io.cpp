// PLACEHOLDER (io helper replaces this file)
#include "petune/io/problem_io.hpp"
