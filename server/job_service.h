// The gRPC JobService: a thin adapter that checks auth, converts requests
// to job-runner and store calls, and maps errors to status codes
// (status_mapping.h). Unary methods do only short, bounded work (validation,
// one SQLite transaction); streams are reactors (stream_reactors.h).
#pragma once

#include "railstab/v1/job_service.grpc.pb.h"
#include "runner/event_hub.h"
#include "runner/job_runner.h"
#include "runner/job_store.h"
#include "railstab/v1/spec.pb.h"
#include "token_auth.h"

namespace railstab::server {

class JobServiceImpl final : public v1::JobService::CallbackService {
 public:
  // `rigs`: the HIL rig profiles, for who may start a session on which
  // (rig_access.h).
  JobServiceImpl(jobs::JobStore& store, jobs::EventHub& hub, jobs::JobRunner& runner,
                 TokenAuth auth, v1::HilRigs rigs = {});

  grpc::ServerUnaryReactor* SubmitJob(grpc::CallbackServerContext* context,
                                      const v1::SubmitJobRequest* request,
                                      v1::SubmitJobResponse* response) override;
  grpc::ServerUnaryReactor* GetJob(grpc::CallbackServerContext* context,
                                   const v1::GetJobRequest* request, v1::Job* response) override;
  grpc::ServerUnaryReactor* ListJobs(grpc::CallbackServerContext* context,
                                     const v1::ListJobsRequest* request,
                                     v1::ListJobsResponse* response) override;
  grpc::ServerUnaryReactor* EmergencyStop(grpc::CallbackServerContext* context,
                                          const v1::EmergencyStopRequest* request, v1::Job* response) override;
  grpc::ServerUnaryReactor* CancelJob(grpc::CallbackServerContext* context,
                                      const v1::CancelJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerUnaryReactor* DeleteJob(grpc::CallbackServerContext* context,
                                      const v1::DeleteJobRequest* request,
                                      v1::Job* response) override;
  grpc::ServerWriteReactor<v1::JobEvent>* WatchJob(grpc::CallbackServerContext* context,
                                                   const v1::WatchJobRequest* request) override;
  grpc::ServerWriteReactor<v1::ResultChunk>* FetchResult(
      grpc::CallbackServerContext* context, const v1::FetchResultRequest* request) override;
  grpc::ServerBidiReactor<v1::CosimClientMessage, v1::CosimServerMessage>* Cosimulate(
      grpc::CallbackServerContext* context) override;

 private:
  v1::Job LoadJob(const std::string& id, bool include_spec = false) const;

  jobs::JobStore& store_;
  jobs::EventHub& hub_;
  jobs::JobRunner& runner_;
  const TokenAuth auth_;
  const v1::HilRigs rigs_;
};

}  // namespace railstab::server
