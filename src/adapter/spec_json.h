// The proto3 JSON mapping of job specs and results, through protobuf's own
// parser and printer: snake_case and lowerCamelCase names are accepted, enums
// are names, and an unknown field is an InvalidArgument naming the field.
#pragma once

#include <string>
#include <string_view>

#include <google/protobuf/message.h>

#include "railstab/v1/spec.pb.h"

namespace railstab::jobs {

// Parses `json` into `message`; throws InvalidArgument with protobuf's
// message (which names the offending field) prefixed by `what`.
void ParseJson(std::string_view what, std::string_view json,
               google::protobuf::Message* message);

railstab::v1::JobSpec ParseJobSpecJson(std::string_view json);

// Prints with proto field names and every primitive field, so that zero and
// false values appear (a summary's `stable: false` must not vanish).
std::string ToJson(const google::protobuf::Message& message, bool pretty = true);

}  // namespace railstab::jobs
