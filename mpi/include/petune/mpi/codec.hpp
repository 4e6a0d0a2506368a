// The bytes of one evaluation between MPI ranks: every double as its raw
// 8 bytes (never through text), so a result decoded on rank 0 is bit for
// bit what the worker computed, and a run over MPI equals a threaded one.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "petune/search/problem.hpp"

namespace petune::mpi {

using Bytes = std::vector<std::uint8_t>;

// Appends `d` (fitness, residuals, status, reason, metrics, the decoded
// parameters as CBOR, wall_time) to `out`.
void EncodeDetail(const tuning::EvaluationDetail& d, Bytes* out);
// Decodes what EncodeDetail wrote, from `*pos` on (advanced past it).
// Throws petune::Error on truncated or malformed bytes.
tuning::EvaluationDetail DecodeDetail(const Bytes& in, std::size_t* pos);

// The primitive fields, exposed for the messages of mpi_backend.cpp.
void PutU64(std::uint64_t v, Bytes* out);
void PutDouble(double v, Bytes* out);
void PutString(const std::string& s, Bytes* out);
std::uint64_t GetU64(const Bytes& in, std::size_t* pos);
double GetDouble(const Bytes& in, std::size_t* pos);
std::string GetString(const Bytes& in, std::size_t* pos);

// FNV-1a, 64 bits: the same on every rank (std::hash need not be).
std::uint64_t Fingerprint(const std::string& text);

}  // namespace petune::mpi
