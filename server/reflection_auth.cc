#include "reflection_auth.h"

#include <string>
#include <string_view>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <grpcpp/support/byte_buffer.h>

namespace railstab::server {
namespace {

using grpc::experimental::InterceptionHookPoints;

constexpr std::string_view kReflectionPrefix = "/grpc.reflection.";

// A serialized ServerReflectionResponse carrying only error_response
// {error_code, error_message}; its type comes from the descriptor pool of
// the linked reflection library.
std::string ErrorResponse(const grpc::Status& status) {
  namespace pb = google::protobuf;
  const pb::Descriptor* type = pb::DescriptorPool::generated_pool()->FindMessageTypeByName(
      "grpc.reflection.v1alpha.ServerReflectionResponse");
  if (type == nullptr) return {};
  pb::DynamicMessageFactory factory;
  std::unique_ptr<pb::Message> response(factory.GetPrototype(type)->New());
  const pb::FieldDescriptor* error_field = type->FindFieldByName("error_response");
  if (error_field == nullptr) return {};
  pb::Message* error = response->GetReflection()->MutableMessage(response.get(), error_field, &factory);
  const pb::Descriptor* error_type = error->GetDescriptor();
  error->GetReflection()->SetInt32(error, error_type->FindFieldByName("error_code"),
                                   static_cast<int>(status.error_code()));
  error->GetReflection()->SetString(error, error_type->FindFieldByName("error_message"),
                                    status.error_message());
  return response->SerializeAsString();
}

class ReflectionAuthInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit ReflectionAuthInterceptor(const TokenAuth& auth) : auth_(auth) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA)) {
      if (const auto* metadata = methods->GetRecvInitialMetadata()) {
        status_ = auth_.CheckMetadata(*metadata);
      }
    }
    if (!status_.ok()) {
      if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_MESSAGE)) {
        if (grpc::ByteBuffer* message = methods->GetSerializedSendMessage()) {
          const std::string bytes = ErrorResponse(status_);
          grpc::Slice slice(bytes);
          *message = grpc::ByteBuffer(&slice, 1);
        }
      }
      if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
        methods->ModifySendStatus(status_);
      }
    }
    methods->Proceed();
  }

 private:
  const TokenAuth& auth_;
  // UNAUTHENTICATED until the metadata has been checked.
  grpc::Status status_{grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization' metadata"};
};

class ReflectionAuthFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit ReflectionAuthFactory(TokenAuth auth) : auth_(std::move(auth)) {}

  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    const std::string_view method = info->method() ? info->method() : "";
    if (method.substr(0, kReflectionPrefix.size()) != kReflectionPrefix) return nullptr;
    return new ReflectionAuthInterceptor(auth_);
  }

 private:
  const TokenAuth auth_;  // lives as long as the server, which owns the factory
};

}  // namespace

std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>
ReflectionAuthInterceptors(const TokenAuth& auth) {
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> out;
  if (auth.enabled()) out.push_back(std::make_unique<ReflectionAuthFactory>(auth));
  return out;
}

}  // namespace railstab::server
