// Bearer-token auth on and off; TLS with a throw-away certificate.
#include <cstdlib>

#include <gtest/gtest.h>

#include "harness.h"
#include "health_check.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

grpc::StatusCode ListStatus(client::Connection& connection) {
  v1::ListJobsRequest request;
  v1::ListJobsResponse response;
  auto context = connection.Context();
  return connection.stub().ListJobs(context.get(), request, &response).error_code();
}

TEST(ServiceAuth, TokenRequiredWhenConfigured) {
  const auto dir = MakeTempDir("auth");
  WriteText(dir / "token", "s3cret-token\n");
  ServerProcess server(dir / "data", {"--token-file", (dir / "token").string()});

  auto anonymous = server.Connect();
  EXPECT_EQ(ListStatus(anonymous), grpc::StatusCode::UNAUTHENTICATED);
  try {
    SubmitJson(anonymous, SimulationSpec(0.5));
    ADD_FAILURE() << "accepted without a token";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::UNAUTHENTICATED);
  }
  try {
    CollectEvents(anonymous, "whatever");
    ADD_FAILURE() << "watched without a token";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code, grpc::StatusCode::UNAUTHENTICATED);
  }
  auto wrong = server.Connect("not-the-token");
  EXPECT_EQ(ListStatus(wrong), grpc::StatusCode::UNAUTHENTICATED);
  auto right = server.Connect("s3cret-token");
  EXPECT_EQ(ListStatus(right), grpc::StatusCode::OK);
  // Health stays open for probes.
  EXPECT_EQ(client::CheckHealth(anonymous.channel(), std::chrono::seconds(2)),
            client::Health::kServing);

  const CliResult without = RunCli({"run", ExamplePath("paper_passive.json").string(),
                                    "--server", server.address(), "--out",
                                    (dir / "out0").string()});
  EXPECT_EQ(without.exit_code, 3);
  EXPECT_NE(without.err.find("UNAUTHENTICATED"), std::string::npos) << without.err;
  const CliResult with = RunCli({"run", ExamplePath("paper_passive.json").string(), "--server",
                                 server.address(), "--token-file", (dir / "token").string(),
                                 "--out", (dir / "out1").string()});
  EXPECT_EQ(with.exit_code, 0) << with.err;
}

TEST(ServiceAuth, NoTokenNeededWhenNotConfigured) {
  ServerProcess server(MakeTempDir("noauth"));
  auto anonymous = server.Connect();
  EXPECT_EQ(ListStatus(anonymous), grpc::StatusCode::OK);
  const CliResult health = RunCli({"health", "--server", server.address()});
  EXPECT_EQ(health.exit_code, 0);
  EXPECT_EQ(health.out, "SERVING\n");
}

TEST(ServiceAuth, TlsWithSelfSignedCertificate) {
  const auto dir = MakeTempDir("tls");
  const std::string command =
      "openssl req -x509 -newkey rsa:2048 -nodes -days 1 -subj /CN=localhost "
      "-addext subjectAltName=IP:127.0.0.1 -keyout " + (dir / "key.pem").string() +
      " -out " + (dir / "cert.pem").string() + " >/dev/null 2>&1";
  if (std::system(command.c_str()) != 0) GTEST_SKIP() << "openssl not available";
  ServerProcess server(dir / "data", {"--tls-cert", (dir / "cert.pem").string(), "--tls-key",
                                      (dir / "key.pem").string()});
  const CliResult plain = RunCli({"list", "--server", server.address()}, std::chrono::seconds(30));
  EXPECT_NE(plain.exit_code, 0);
  const CliResult tls = RunCli({"run", ExamplePath("paper_passive.json").string(), "--server",
                                server.address(), "--ca-cert", (dir / "cert.pem").string(),
                                "--out", (dir / "out").string()});
  EXPECT_EQ(tls.exit_code, 0) << tls.err;
}

}  // namespace
}  // namespace railstab::testing
