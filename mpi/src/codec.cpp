#include "petune/mpi/codec.hpp"

#include <cstring>
#include <nlohmann/json.hpp>

#include "petune/core/errors.hpp"

namespace petune::mpi {

namespace {

void Need(const Bytes& in, std::size_t pos, std::size_t n) {
  if (pos > in.size() || in.size() - pos < n)
    throw Error("MPI: a truncated evaluation message (" + std::to_string(in.size()) + " bytes)");
}

void PutVector(const tuning::Vector& v, Bytes* out) {
  PutU64(v.size(), out);
  for (double x : v) PutDouble(x, out);
}

tuning::Vector GetVector(const Bytes& in, std::size_t* pos) {
  const std::uint64_t n = GetU64(in, pos);
  Need(in, *pos, n * sizeof(double));
  tuning::Vector v(n);
  for (double& x : v) x = GetDouble(in, pos);
  return v;
}

}  // namespace

void PutU64(std::uint64_t v, Bytes* out) {
  std::uint8_t b[sizeof v];
  std::memcpy(b, &v, sizeof v);
  out->insert(out->end(), b, b + sizeof v);
}

void PutDouble(double v, Bytes* out) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof v);
  PutU64(bits, out);
}

void PutString(const std::string& s, Bytes* out) {
  PutU64(s.size(), out);
  out->insert(out->end(), s.begin(), s.end());
}

std::uint64_t GetU64(const Bytes& in, std::size_t* pos) {
  std::uint64_t v = 0;
  Need(in, *pos, sizeof v);
  std::memcpy(&v, in.data() + *pos, sizeof v);
  *pos += sizeof v;
  return v;
}

double GetDouble(const Bytes& in, std::size_t* pos) {
  const std::uint64_t bits = GetU64(in, pos);
  double v = 0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::string GetString(const Bytes& in, std::size_t* pos) {
  const std::uint64_t n = GetU64(in, pos);
  Need(in, *pos, n);
  std::string s(reinterpret_cast<const char*>(in.data() + *pos), n);
  *pos += n;
  return s;
}

void EncodeDetail(const tuning::EvaluationDetail& d, Bytes* out) {
  PutVector(d.fitness, out);
  PutVector(d.residuals, out);
  PutU64(static_cast<std::uint64_t>(d.evaluation.status), out);
  PutString(d.evaluation.reason, out);
  PutU64(d.evaluation.metrics.size(), out);
  for (const auto& [name, value] : d.evaluation.metrics) {
    PutString(name, out);
    PutDouble(value, out);
  }
  // CBOR keeps every double exactly (as float64, or float32 when that is
  // exact), unlike text.
  const Bytes cbor = nlohmann::json::to_cbor(d.parameters);
  PutU64(cbor.size(), out);
  out->insert(out->end(), cbor.begin(), cbor.end());
  PutDouble(d.wall_time, out);
}

tuning::EvaluationDetail DecodeDetail(const Bytes& in, std::size_t* pos) {
  tuning::EvaluationDetail d;
  d.fitness = GetVector(in, pos);
  d.residuals = GetVector(in, pos);
  d.evaluation.status = static_cast<objectives::EvaluationStatus>(GetU64(in, pos));
  d.evaluation.reason = GetString(in, pos);
  const std::uint64_t metrics = GetU64(in, pos);
  for (std::uint64_t k = 0; k < metrics; ++k) {
    std::string name = GetString(in, pos);
    d.evaluation.metrics[std::move(name)] = GetDouble(in, pos);
  }
  const std::uint64_t n = GetU64(in, pos);
  Need(in, *pos, n);
  try {
    d.parameters = nlohmann::json::from_cbor(in.begin() + static_cast<std::ptrdiff_t>(*pos),
                                             in.begin() + static_cast<std::ptrdiff_t>(*pos + n));
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("MPI: a malformed evaluation message (") + e.what() + ")");
  }
  *pos += n;
  d.wall_time = GetDouble(in, pos);
  return d;
}

std::uint64_t Fingerprint(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace petune::mpi
