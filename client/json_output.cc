#include "json_output.h"

#include <google/protobuf/struct.pb.h>

#include "adapter/spec_json.h"

namespace railstab::client {
namespace {

std::string Quoted(const std::string& text) {
  google::protobuf::Value value;
  value.set_string_value(text);
  return jobs::ToJson(value, false);
}

}  // namespace

std::string FetchJson(const std::string& job_id, const std::filesystem::path& out,
                      const std::vector<std::string>& names) {
  std::string files;
  for (const std::string& name : names) {
    files += (files.empty() ? "" : ",") + Quoted((out / name).string());
  }
  return "{\"job_id\":" + Quoted(job_id) + ",\"files\":[" + files + "]}";
}

std::string HealthJson(const std::string& server, Health health, const std::string& detail) {
  const char* status = health == Health::kServing      ? "SERVING"
                       : health == Health::kNotServing ? "NOT_SERVING"
                                                       : "UNREACHABLE";
  std::string out = "{\"server\":" + Quoted(server) + ",\"status\":\"" + status + "\"";
  if (health == Health::kUnreachable && !detail.empty()) out += ",\"detail\":" + Quoted(detail);
  return out + "}";
}

}  // namespace railstab::client
