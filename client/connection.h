// How the CLI (and the integration tests) reach a server: a channel to
// --server (plaintext, or TLS with --ca-cert), the bearer token of
// --token-file on every call, and the JobService stub.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>

#include "railstab/v1/job_service.grpc.pb.h"

namespace railstab::client {

struct ConnectionOptions {
  std::string server;      // host:port
  std::string token_file;  // empty: no token
  std::string ca_cert;     // PEM roots; non-empty: TLS
};

std::shared_ptr<grpc::Channel> MakeChannel(const ConnectionOptions& options);

class Connection {
 public:
  Connection(std::shared_ptr<grpc::Channel> channel, std::string token);
  static Connection Open(const ConnectionOptions& options);

  // A context carrying the token, with a deadline unless `timeout` is empty.
  std::unique_ptr<grpc::ClientContext> Context(
      std::optional<std::chrono::milliseconds> timeout = std::chrono::seconds(30)) const;
  v1::JobService::Stub& stub() { return *stub_; }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

 private:
  std::shared_ptr<grpc::Channel> channel_;
  std::string token_;
  std::unique_ptr<v1::JobService::Stub> stub_;
};

// The RPC failed: its status code and message, for the CLI's exit status.
class RpcError : public std::runtime_error {
 public:
  explicit RpcError(const grpc::Status& status)
      : std::runtime_error(status.error_message()), code(status.error_code()) {}
  grpc::StatusCode code;
};

// Throws RpcError unless ok.
void Check(const grpc::Status& status);

}  // namespace railstab::client
