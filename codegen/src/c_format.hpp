// Private to petune::codegen: C initializers and comments for the C exports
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

// The shortest decimal form of v rounded to float that reads back as that
// float (strtof), as a float literal: 0.3f, 1.0f, 1e-05f.
inline std::string CFloatNumber(double v) {
  const float f = static_cast<float>(v);
  char buffer[64];
  for (int precision = 6; precision <= 9; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, static_cast<double>(f));
    if (std::strtof(buffer, nullptr) == f) break;
  }
  std::string s = buffer;
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s + "f";
}

// A literal of the generated code's real type (export --real).
inline std::string CReal(double v, bool single) { return single ? CFloatNumber(v) : CNumber(v); }

// A fully bracketed initializer; an empty matrix becomes {{0}}.
inline std::string CMatrix(const Eigen::MatrixXd& m, bool single = false) {
  if (m.rows() == 0 || m.cols() == 0) return "{{0}}";
  std::ostringstream o;
  o << "{";
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    o << (r ? ", " : "") << "{";
    for (Eigen::Index c = 0; c < m.cols(); ++c) o << (c ? ", " : "") << CReal(m(r, c), single);
    o << "}";
  }
  o << "}";
  return o.str();
}

inline std::string CVector(const Eigen::VectorXd& v, bool single = false) {
  if (v.size() == 0) return "{0}";
  std::ostringstream o;
  o << "{";
  for (Eigen::Index r = 0; r < v.size(); ++r) o << (r ? ", " : "") << CReal(v(r), single);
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
