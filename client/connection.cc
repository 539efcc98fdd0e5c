#include "connection.h"


#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>

#include "core/read_file.h"
#include "token_auth.h"

namespace railstab::client {
namespace {

constexpr int kMaxMessageBytes = 64 << 20;

std::string ReadAll(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes) throw std::runtime_error("cannot read " + path);
  return std::move(*bytes);
}

}  // namespace

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionOptions& options) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(kMaxMessageBytes);
  args.SetMaxSendMessageSize(kMaxMessageBytes);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (options.ca_cert.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = ReadAll(options.ca_cert);
    credentials = grpc::SslCredentials(ssl);
  }
  return grpc::CreateCustomChannel(options.server, credentials, args);
}

Connection::Connection(std::shared_ptr<grpc::Channel> channel, std::string token)
    : channel_(std::move(channel)),
      token_(std::move(token)),
      stub_(v1::JobService::NewStub(channel_)) {}

Connection Connection::Open(const ConnectionOptions& options) {
  std::string token;
  if (!options.token_file.empty()) token = server::ReadTokenFile(options.token_file);
  return Connection(MakeChannel(options), std::move(token));
}

std::unique_ptr<grpc::ClientContext> Connection::Context(
    std::optional<std::chrono::milliseconds> timeout) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  if (timeout) context->set_deadline(std::chrono::system_clock::now() + *timeout);
  return context;
}

void Check(const grpc::Status& status) {
  if (!status.ok()) throw RpcError(status);
}

}  // namespace railstab::client
