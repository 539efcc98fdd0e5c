#include "kinds/job_kinds.h"

namespace railstab::jobs {

JobKindRegistry DefaultJobKinds(const KindOptions& options) {
  JobKindRegistry registry;
  registry.Add(MakeLinearSimulationJob());
  registry.Add(MakeLinearAnalysisJob());
  registry.Add(MakeOptimisationJob(options));
  registry.Add(MakeVehicleSimulationJob());
  registry.Add(MakeVehicleAnalysisJob());
  registry.Add(MakeActuatorStudyJob());
  registry.Add(MakeDelayIdentificationJob(options));
  registry.Add(MakeHilSessionJob(options));
  registry.Add(MakeSweepJob(options));
  return registry;
}

}  // namespace railstab::jobs
