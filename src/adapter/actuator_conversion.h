// Conversion of the actuator study and the delay identification specs
// (proto/railstab/v1/spec.proto: ActuatorStudy, HilDelayIdentification) into
// the library's configs, validated (InvalidArgument naming the field and the
// allowed range) and within the server's limits (ResourceExhausted).
#pragma once

#include <string_view>
#include <vector>

#include "analysis/actuator_study.h"
#include "analysis/delay_identification.h"
#include "core/service_limits.h"
#include "hil/delay_signals.h"
#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

ActuatorStudyConfig ValidatedActuatorStudy(std::string_view prefix, const v1::ActuatorStudy& spec,
                                           const ServiceLimits& limits);

struct DelayIdentificationJobConfig {
  bool generated = true;          // no rows: the record comes from the emulated actuator
  hil::DelaySignalSetup setup;    // generated records
  std::vector<double> time, command, measured;  // rows
  DelayIdentificationConfig identify;           // model set for an INERTIAL actuator
  std::string rig;                // non-empty: the command goes to this rig (generated is then true)
  int adapter_channel = 0;
};

DelayIdentificationJobConfig ValidatedDelayIdentification(std::string_view prefix,
                                                          const v1::HilDelayIdentification& spec,
                                                          const ServiceLimits& limits);

}  // namespace railstab::jobs
