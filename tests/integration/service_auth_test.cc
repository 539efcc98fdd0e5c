// Bearer-token auth on and off; the token table and its HIL scopes; TLS
// with a throw-away certificate.
#include <cstdlib>

#include <gtest/gtest.h>

#include "harness.h"
#include "health_check.h"
#include "test_util.h"
#include "token_auth.h"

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

TEST(ServiceAuth, TokenTableParsesScopesAndNamesTheBadLine) {
  const auto entries = server::ParseTokenTable(
      "# operators\n  ops-token  hil:bogie-rig-1 hil:bogie-rig-2\r\n\nuser-token\nall-token hil:*\n", "t");
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].token, "ops-token");
  EXPECT_TRUE(entries[0].HasScope("hil:bogie-rig-2"));
  EXPECT_FALSE(entries[0].HasScope("hil:bogie-rig-3"));
  EXPECT_FALSE(entries[1].HasScope("hil:bogie-rig-1"));
  EXPECT_TRUE(entries[2].HasScope("hil:anything"));
  auto error = [](std::string_view text) {
    try {
      server::ParseTokenTable(text, "tokens");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error("a\nb admin\n"), "tokens line 2: unknown scope 'admin' (scopes: hil:<rig id of 1..32 characters>, hil:*)");
  EXPECT_EQ(error("a\n# c\na hil:x\n"), "tokens line 3: this token is given twice");
  EXPECT_EQ(error("a hil:\n"), "tokens line 1: unknown scope 'hil:' (scopes: hil:<rig id of 1..32 characters>, hil:*)");
  // A client's file: its first token, scopes or not.
  const auto dir = MakeTempDir("tokens");
  WriteText(dir / "t", "# mine\nops-token hil:*\nother\n");
  EXPECT_EQ(server::ReadTokenFile((dir / "t").string()), "ops-token");
}

// Easy to stop, hard to start: a session on a hardware rig needs the
// hil:<rig> scope or the rig's allowed_tokens; an emulator rig any token.
// A refused submission leaves no job behind.
TEST(ServiceAuth, HardwareRigNeedsTheHilScope) {
  const auto dir = MakeTempDir("rig-scope");
  WriteText(dir / "tokens", "# operators\nops-token hil:bogie-rig-1\nuser-token\nlisted-token\n");
  WriteText(dir / "rigs.json", R"({"rigs": [
    {"id": "bogie-rig-1", "kind": "UDP", "endpoint": "127.0.0.1:9"},
    {"id": "bogie-rig-2", "kind": "UDP", "endpoint": "127.0.0.1:9", "allowed_tokens": ["listed-token"]},
    {"id": "emu", "kind": "EMULATOR", "emulator_args": ["--channels", "2"]}]})");
  ServerProcess server(dir / "data", {"--token-file", (dir / "tokens").string(), "--hil-rigs",
                                      (dir / "rigs.json").string(), "--emulator", RAILSTAB_EMULATOR_BIN});
  auto session = [](const std::string& rig) {
    return R"({"name": "scope", "hil_session": {"rig": ")" + rig + R"(", "duration": 0.5, "ramp_in": 0,
        "ramp_out": 0, "dry_run": 0, "channels": [{"position": "B1_FRONT", "mode": "HARDWARE",
        "adapter_channel": 0}]}})";
  };
  auto outcome = [&](const std::string& token, const std::string& rig) {
    auto connection = server.Connect(token);
    try {
      SubmitJson(connection, session(rig));
    } catch (const client::RpcError& e) {
      return std::make_pair(e.code, std::string(e.what()));
    }
    return std::make_pair(grpc::StatusCode::OK, std::string());
  };
  auto jobs = [&] {
    auto connection = server.Connect("user-token");
    v1::ListJobsRequest request;
    v1::ListJobsResponse response;
    auto context = connection.Context();
    EXPECT_TRUE(connection.stub().ListJobs(context.get(), request, &response).ok());
    return response.jobs_size();
  };
  const auto denied = outcome("user-token", "bogie-rig-1");
  EXPECT_EQ(denied.first, grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_NE(denied.second.find("hil_session.rig 'bogie-rig-1' is a hardware rig: starting a session on it needs a "
                               "token with the scope hil:bogie-rig-1"),
            std::string::npos)
      << denied.second;
  EXPECT_EQ(outcome("ops-token", "bogie-rig-2").first, grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(outcome("listed-token", "bogie-rig-1").first, grpc::StatusCode::PERMISSION_DENIED);
  // A delay identification on a rig drives its hardware too.
  {
    auto connection = server.Connect("user-token");
    try {
      SubmitJson(connection, R"({"hil_delay_identification": {"rig": "bogie-rig-1"}})");
      ADD_FAILURE() << "a delay identification on a hardware rig was accepted without the scope";
    } catch (const client::RpcError& e) {
      EXPECT_EQ(e.code, grpc::StatusCode::PERMISSION_DENIED) << e.what();
      EXPECT_NE(std::string(e.what()).find("hil_delay_identification.rig 'bogie-rig-1' is a hardware rig"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(jobs(), 0);
  EXPECT_EQ(outcome("ops-token", "bogie-rig-1").first, grpc::StatusCode::OK);
  EXPECT_EQ(outcome("listed-token", "bogie-rig-2").first, grpc::StatusCode::OK);
  EXPECT_EQ(outcome("user-token", "emu").first, grpc::StatusCode::OK);
  EXPECT_EQ(jobs(), 3);
  // Other kinds need no scope.
  auto user = server.Connect("user-token");
  EXPECT_FALSE(SubmitJson(user, SimulationSpec(0.5)).id().empty());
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
