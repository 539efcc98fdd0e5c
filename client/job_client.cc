#include "job_client.h"

#include <fstream>
#include <thread>

#include <fmt/format.h>

namespace railstab::client {

v1::Job Submit(Connection& connection, const v1::JobSpec& spec) {
  v1::SubmitJobRequest request;
  *request.mutable_spec() = spec;
  v1::SubmitJobResponse response;
  auto context = connection.Context();
  Check(connection.stub().SubmitJob(context.get(), request, &response));
  return response.job();
}

v1::Job GetJob(Connection& connection, const std::string& job_id, bool include_spec) {
  v1::GetJobRequest request;
  request.set_job_id(job_id);
  request.set_include_spec(include_spec);
  v1::Job job;
  auto context = connection.Context();
  Check(connection.stub().GetJob(context.get(), request, &job));
  return job;
}

v1::Job CancelJob(Connection& connection, const std::string& job_id) {
  v1::CancelJobRequest request;
  request.set_job_id(job_id);
  v1::Job job;
  auto context = connection.Context();
  Check(connection.stub().CancelJob(context.get(), request, &job));
  return job;
}

v1::Job FollowJob(Connection& connection, const std::string& job_id,
                  const std::function<void(const v1::JobEvent&)>& on_event,
                  std::uint64_t from_sequence, int retries) {
  std::uint64_t next = from_sequence == 0 ? 1 : from_sequence;
  for (int attempt = 0;; ++attempt) {
    v1::WatchJobRequest request;
    request.set_job_id(job_id);
    request.set_from_sequence(next);
    auto context = connection.Context(std::nullopt);
    auto reader = connection.stub().WatchJob(context.get(), request);
    v1::JobEvent event;
    while (reader->Read(&event)) {
      next = event.sequence() + 1;
      on_event(event);
    }
    const grpc::Status status = reader->Finish();
    if (status.ok()) return GetJob(connection, job_id);
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE || attempt >= retries) {
      throw RpcError(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200 << std::min(attempt, 4)));
  }
}

std::vector<std::string> FetchResults(Connection& connection, const std::string& job_id,
                                      const std::filesystem::path& folder) {
  std::filesystem::create_directories(folder);
  v1::FetchResultRequest request;
  request.set_job_id(job_id);
  auto context = connection.Context(std::nullopt);
  auto reader = connection.stub().FetchResult(context.get(), request);
  std::vector<std::string> names;
  std::ofstream out;
  std::filesystem::path part;
  v1::ResultChunk chunk;
  while (reader->Read(&chunk)) {
    if (chunk.file().empty() || chunk.file().find('/') != std::string::npos ||
        chunk.file().front() == '.') {
      throw std::runtime_error(fmt::format("server sent a bad file name '{}'", chunk.file()));
    }
    if (!out.is_open()) {
      part = folder / (chunk.file() + ".part");
      out.open(part, std::ios::binary | std::ios::trunc);
      if (!out) throw std::runtime_error("cannot write " + part.string());
    }
    out.write(chunk.data().data(), static_cast<std::streamsize>(chunk.data().size()));
    if (chunk.last()) {
      out.close();
      std::filesystem::rename(part, folder / chunk.file());
      names.push_back(chunk.file());
    }
  }
  Check(reader->Finish());
  return names;
}

}  // namespace railstab::client
