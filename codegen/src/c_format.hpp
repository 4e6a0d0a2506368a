// Private to petune::tuning: C initializers and comments for the C exports
// (export_c.cpp, export_design_header.cpp).
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

namespace petune::codegen::internal {

// The shortest decimal form of a double that reads back as the same double
// (C's strtod, as a C compiler reads a literal): 0.3, not 0.29999999999999999.
inline std::string CNumber(double v) {
  char buffer[64];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, v);
    if (std::strtod(buffer, nullptr) == v) break;
  }
  return buffer;
}

// A fully bracketed initializer; an empty matrix becomes {{0}}.
inline std::string CMatrix(const Eigen::MatrixXd& m) {
  if (m.rows() == 0 || m.cols() == 0) return "{{0}}";
  std::ostringstream o;
  o << "{";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    o << (r ? ", " : "") << "{";
    for (Eigen::Index c = 0; c < m.cols(); ++c) o << (c ? ", " : "") << CNumber(m(r, c));
    o << "}";
  }
  o << "}";
  return o.str();
}

inline std::string CVector(const Eigen::VectorXd& v) {
  if (v.size() == 0) return "{0}";
  std::ostringstream o;
  o << "{";
  for (Eigen::Index r = 0; r < v.size(); ++r) o << (r ? ", " : "") << CNumber(v(r));
  o << "}";
  return o.str();
}

// Text safe inside a C comment: every "*/" becomes "* /".
inline std::string CommentSafe(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    out += s[k];
    if (s[k] == '*' && k + 1 < s.size() && s[k + 1] == '/') out += ' ';
  }
  return out;
}

}  // namespace petune::codegen::internal
