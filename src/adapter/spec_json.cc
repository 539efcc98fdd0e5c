#include "adapter/spec_json.h"

#include <google/protobuf/util/json_util.h>

#include "core/errors.h"

namespace railstab::jobs {

void ParseJson(std::string_view what, std::string_view json,
               google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(
      google::protobuf::StringPiece(json.data(), json.size()), message, options);
  if (!status.ok()) {
    throw InvalidArgument(std::string(what) + ": " + std::string(status.message()));
  }
}

railstab::v1::JobSpec ParseJobSpecJson(std::string_view json) {
  railstab::v1::JobSpec spec;
  ParseJson("job spec", json, &spec);
  return spec;
}

std::string ToJson(const google::protobuf::Message& message, bool pretty) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = pretty;
  options.always_print_primitive_fields = true;
  options.preserve_proto_field_names = true;
  std::string out;
  const auto status = google::protobuf::util::MessageToJsonString(message, &out, options);
  if (!status.ok()) throw std::runtime_error("JSON printing failed: " + std::string(status.message()));
  return out;
}

}  // namespace railstab::jobs
