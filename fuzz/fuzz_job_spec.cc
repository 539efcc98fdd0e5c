// Bytes -> JSON text -> JobSpec (the server's JSON parser) -> the conversion
// and validation a job goes through when it is submitted. Only parses and
// validates: a valid spec is never run. InvalidArgument and
// ResourceExhausted are expected outcomes; anything else escaping, a crash, a
// sanitizer report or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/errors.h"
#include "adapter/spec_conversion.h"
#include "adapter/spec_json.h"
#include "core/service_limits.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace v1 = railstab::v1;
  namespace jobs = railstab::jobs;
  const std::string_view json(reinterpret_cast<const char*>(data), size);
  const railstab::ServiceLimits limits;
  try {
    v1::JobSpec spec;
    jobs::ParseJson("job spec", json, &spec);
    switch (spec.kind_case()) {
      case v1::JobSpec::kLinearSimulation:
        jobs::ValidatedLinearSimulation("linear_simulation", spec.linear_simulation(), limits);
        break;
      case v1::JobSpec::kLinearAnalysis:
        jobs::ValidatedLinearAnalysis("linear_analysis", spec.linear_analysis(), limits);
        break;
      case v1::JobSpec::kOptimisation:
        jobs::ValidatedOptimisation("optimisation", spec.optimisation(), limits);
        break;
      case v1::JobSpec::KIND_NOT_SET:
        break;
    }
  } catch (const railstab::InvalidArgument&) {
  } catch (const railstab::ResourceExhausted&) {
  }
  return 0;
}
