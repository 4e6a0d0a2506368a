// Private to petune::tuning: the writers' formatting helpers, shared with
// the robustness study (petune/objectives/internal/format.hpp), and the
// certificate entries of a metrics object (petune/io/run_outputs.hpp).
#pragma once

#include "petune/io/run_outputs.hpp"
#include "petune/objectives/internal/format.hpp"

namespace petune::tuning::internal {

using io::CertificateMargins;
using objectives::internal::Fmt;
using objectives::internal::FormatNumber;
using objectives::internal::MetricOrNaN;
using objectives::internal::MetricsJson;
using objectives::internal::NumberOrNull;

}  // namespace petune::tuning::internal
