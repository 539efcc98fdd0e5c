// What the API's job states mean, for every side of it (the runner, the
// service and the CLI): a terminal state is final, its job never runs again
// on its own.
#pragma once

#include "railstab/v1/job_service.pb.h"

namespace railstab::v1 {

inline bool IsTerminal(JobState state) {
  return state == SUCCEEDED || state == FAILED || state == CANCELLED || state == INTERRUPTED;
}

}  // namespace railstab::v1
