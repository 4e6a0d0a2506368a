// The bytes between MPI ranks (petune/mpi/codec.hpp): a detail decodes to
// exactly what was encoded, doubles bit for bit (NaN, -0, subnormals, the
// parameters' JSON numbers), and damaged bytes are an error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "petune/core/errors.hpp"
#include "petune/mpi/codec.hpp"

namespace {

using petune::mpi::Bytes;
using petune::tuning::EvaluationDetail;

std::uint64_t Bits(double v) {
  std::uint64_t b = 0;
  std::memcpy(&b, &v, sizeof v);
  return b;
}

EvaluationDetail Sample() {
  EvaluationDetail d;
  d.fitness = {0.1 + 0.2, -0.0, std::numeric_limits<double>::denorm_min(),
               std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
  d.residuals = {1.0 / 3.0};
  d.evaluation.status = petune::objectives::EvaluationStatus::kOutOfScope;
  d.evaluation.reason = "pruned at t = 1.5 s";
  d.evaluation.metrics = {{"messages", 123.0}, {"convergence_time", 4.0 / 7.0}};
  d.parameters = {{"mu", {1.0 / 9.0, 2.5e-300}}, {"name", "x"}, {"n", 3}, {"flag", true}};
  d.wall_time = 0.012345678901234567;
  return d;
}

TEST(MpiCodec, RoundTripIsBitExact) {
  const EvaluationDetail d = Sample();
  Bytes bytes;
  petune::mpi::PutU64(7, &bytes);  // a prefix, as in a result message
  petune::mpi::EncodeDetail(d, &bytes);
  std::size_t pos = 0;
  EXPECT_EQ(petune::mpi::GetU64(bytes, &pos), 7u);
  const EvaluationDetail e = petune::mpi::DecodeDetail(bytes, &pos);
  EXPECT_EQ(pos, bytes.size());
  ASSERT_EQ(e.fitness.size(), d.fitness.size());
  for (std::size_t i = 0; i < d.fitness.size(); ++i)
    EXPECT_EQ(Bits(e.fitness[i]), Bits(d.fitness[i])) << i;
  ASSERT_EQ(e.residuals.size(), 1u);
  EXPECT_EQ(Bits(e.residuals[0]), Bits(d.residuals[0]));
  EXPECT_EQ(e.evaluation.status, d.evaluation.status);
  EXPECT_EQ(e.evaluation.reason, d.evaluation.reason);
  EXPECT_EQ(e.evaluation.metrics, d.evaluation.metrics);
  EXPECT_EQ(e.parameters, d.parameters);
  EXPECT_EQ(e.parameters.dump(), d.parameters.dump());
  EXPECT_EQ(Bits(e.parameters["mu"][0].get<double>()), Bits(1.0 / 9.0));
  EXPECT_EQ(Bits(e.wall_time), Bits(d.wall_time));
}

TEST(MpiCodec, TruncatedBytesAreAnError) {
  Bytes bytes;
  petune::mpi::EncodeDetail(Sample(), &bytes);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, bytes.size() / 2, bytes.size() - 1}) {
    const Bytes part(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    std::size_t pos = 0;
    EXPECT_THROW(petune::mpi::DecodeDetail(part, &pos), petune::Error) << cut;
  }
}

TEST(MpiCodec, FingerprintIsFnv1a) {
  // The published FNV-1a 64 values: the same on every rank and build.
  EXPECT_EQ(petune::mpi::Fingerprint(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(petune::mpi::Fingerprint("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_NE(petune::mpi::Fingerprint("tune a"), petune::mpi::Fingerprint("tune b"));
}

}  // namespace
