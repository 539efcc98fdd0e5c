#include "health_check.h"

#include <future>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/support/byte_buffer.h>

namespace railstab::client {

Health CheckHealth(const std::shared_ptr<grpc::Channel>& channel,
                   std::chrono::milliseconds timeout, std::string* detail) {
  grpc::GenericStub stub(channel);
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + timeout);
  grpc::ByteBuffer request;  // empty HealthCheckRequest: service ""
  grpc::Slice empty;
  request = grpc::ByteBuffer(&empty, 1);
  grpc::ByteBuffer response;
  std::promise<grpc::Status> done;
  stub.UnaryCall(&context, "/grpc.health.v1.Health/Check", grpc::StubOptions(), &request,
                 &response, [&done](grpc::Status status) { done.set_value(status); });
  const grpc::Status status = done.get_future().get();
  if (!status.ok()) {
    if (detail) *detail = status.error_message();
    return Health::kUnreachable;
  }
  std::vector<grpc::Slice> slices;
  response.Dump(&slices);
  std::string bytes;
  for (const grpc::Slice& slice : slices) {
    bytes.append(reinterpret_cast<const char*>(slice.begin()), slice.size());
  }
  // Field 1, varint: tag 0x08 then the ServingStatus (1 SERVING, 2 NOT_SERVING).
  if (bytes.size() >= 2 && bytes[0] == 0x08 && bytes[1] == 0x01) return Health::kServing;
  return Health::kNotServing;
}

}  // namespace railstab::client
