#include "job_service.h"

#include <deque>

#include <fmt/format.h>

#include "core/errors.h"
#include "cosim_reactor.h"
#include "rig_access.h"
#include "railstab/v1/job_state.h"
#include "runner/event_feed.h"
#include "runner/job_errors.h"
#include "status_mapping.h"
#include "stream_reactors.h"

namespace railstab::server {
namespace {

// Answers a unary call with the auth check and then `work`'s outcome.
template <class Work>
grpc::ServerUnaryReactor* Answer(grpc::CallbackServerContext* context, const TokenAuth& auth,
                                 Work&& work) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  grpc::Status status = auth.Check(*context);
  if (status.ok()) status = StatusOf(work);
  reactor->Finish(status);
  return reactor;
}

}  // namespace

JobServiceImpl::JobServiceImpl(jobs::JobStore& store, jobs::EventHub& hub,
                               jobs::JobRunner& runner, TokenAuth auth, v1::HilRigs rigs)
    : store_(store), hub_(hub), runner_(runner), auth_(std::move(auth)), rigs_(std::move(rigs)) {}

v1::Job JobServiceImpl::LoadJob(const std::string& id, bool include_spec) const {
  auto job = store_.GetJob(id, include_spec);
  if (!job) throw jobs::NotFound(fmt::format("no job with id '{}'", id));
  return *job;
}

grpc::ServerUnaryReactor* JobServiceImpl::SubmitJob(grpc::CallbackServerContext* context,
                                                    const v1::SubmitJobRequest* request,
                                                    v1::SubmitJobResponse* response) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  grpc::Status status = auth_.Check(*context);
  if (status.ok()) status = CheckRigAccess(auth_, context->client_metadata(), request->spec(), rigs_);
  if (status.ok()) status = StatusOf([&] { *response->mutable_job() = runner_.Submit(request->spec()); });
  reactor->Finish(status);
  return reactor;
}

grpc::ServerUnaryReactor* JobServiceImpl::GetJob(grpc::CallbackServerContext* context,
                                                 const v1::GetJobRequest* request,
                                                 v1::Job* response) {
  return Answer(context, auth_,
                [&] { *response = LoadJob(request->job_id(), request->include_spec()); });
}

grpc::ServerUnaryReactor* JobServiceImpl::ListJobs(grpc::CallbackServerContext* context,
                                                   const v1::ListJobsRequest* request,
                                                   v1::ListJobsResponse* response) {
  return Answer(context, auth_, [&] {
    jobs::ListQuery query;
    for (int state : request->states()) query.states.push_back(static_cast<v1::JobState>(state));
    query.kinds.assign(request->kinds().begin(), request->kinds().end());
    query.page_size = request->page_size();
    query.page_token = request->page_token();
    jobs::ListPage page = store_.ListJobs(query);
    response->mutable_jobs()->Assign(page.jobs.begin(), page.jobs.end());
    response->set_next_page_token(page.next_page_token);
  });
}

grpc::ServerUnaryReactor* JobServiceImpl::CancelJob(grpc::CallbackServerContext* context,
                                                    const v1::CancelJobRequest* request,
                                                    v1::Job* response) {
  return Answer(context, auth_, [&] { *response = runner_.Cancel(request->job_id()); });
}

grpc::ServerUnaryReactor* JobServiceImpl::DeleteJob(grpc::CallbackServerContext* context,
                                                    const v1::DeleteJobRequest* request,
                                                    v1::Job* response) {
  return Answer(context, auth_, [&] {
    if (request->job_id().empty()) throw railstab::InvalidArgument("job_id: required (a job id from SubmitJob)");
    *response = runner_.Delete(request->job_id());
  });
}

grpc::ServerUnaryReactor* JobServiceImpl::EmergencyStop(grpc::CallbackServerContext* context,
                                                        const v1::EmergencyStopRequest* request,
                                                        v1::Job* response) {
  return Answer(context, auth_,
                [&] { *response = runner_.EmergencyStop(request->job_id(), request->reason()); });
}

grpc::ServerWriteReactor<v1::JobEvent>* JobServiceImpl::WatchJob(
    grpc::CallbackServerContext* context, const v1::WatchJobRequest* request) {
  grpc::Status status = auth_.Check(*context);
  if (status.ok()) status = StatusOf([&] { LoadJob(request->job_id()); });
  if (!status.ok()) return new FailedWriteReactor<v1::JobEvent>(status);
  return new WatchReactor(store_, hub_, request->job_id(), request->from_sequence());
}

grpc::ServerWriteReactor<v1::ResultChunk>* JobServiceImpl::FetchResult(
    grpc::CallbackServerContext* context, const v1::FetchResultRequest* request) {
  std::deque<v1::ResultFile> files;
  grpc::Status status = auth_.Check(*context);
  if (status.ok()) {
    status = StatusOf([&] {
      const v1::Job job = LoadJob(request->job_id());
      if (!v1::IsTerminal(job.state())) {
        throw jobs::FailedPrecondition(fmt::format(
            "job {} is {}; its results can be fetched once it has finished", job.id(),
            v1::JobState_Name(job.state())));
      }
      for (const v1::ResultFile& file : job.result_files()) {
        if (request->file().empty() || request->file() == file.name()) files.push_back(file);
      }
      if (!request->file().empty() && files.empty()) {
        throw jobs::NotFound(fmt::format("job {} has no result file '{}'", job.id(),
                                         request->file()));
      }
    });
  }
  if (!status.ok()) return new FailedWriteReactor<v1::ResultChunk>(status);
  return new FetchReactor(store_.JobFolder(request->job_id()), std::move(files));
}

grpc::ServerBidiReactor<v1::CosimClientMessage, v1::CosimServerMessage>* JobServiceImpl::Cosimulate(
    grpc::CallbackServerContext* context) {
  return new CosimReactor(store_, hub_, runner_, auth_.Check(*context));
}

}  // namespace railstab::server
