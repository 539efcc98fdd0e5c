// DeleteJob and `railstab delete`, retention (--max-jobs, --retain-days),
// the token on reflection, `railstab plot`, `health --json`, `fetch --json`
// and the server's range checks on its retention flags.
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/support/sync_stream.h>
#include <grpcpp/support/byte_buffer.h>
#include <gtest/gtest.h>

#include "harness.h"
#include "test_util.h"

namespace railstab::testing {
namespace {

v1::Job RunToEnd(client::Connection& connection, double duration = 0.5) {
  const v1::Job job = SubmitJson(connection, SimulationSpec(duration));
  EXPECT_EQ(WaitForTerminalState(connection, job.id(), std::chrono::seconds(60)), v1::SUCCEEDED);
  return job;
}

grpc::StatusCode GetStatus(client::Connection& connection, const std::string& id) {
  v1::GetJobRequest request;
  request.set_job_id(id);
  v1::Job job;
  auto context = connection.Context();
  return connection.stub().GetJob(context.get(), request, &job).error_code();
}

std::vector<std::string> ListIds(client::Connection& connection) {
  v1::ListJobsRequest request;
  request.set_page_size(500);
  v1::ListJobsResponse response;
  auto context = connection.Context();
  EXPECT_TRUE(connection.stub().ListJobs(context.get(), request, &response).ok());
  std::vector<std::string> ids;
  for (const v1::Job& job : response.jobs()) ids.push_back(job.id());
  return ids;
}

// A long simulation, submitted and watched until it is RUNNING (an empty
// job when it never gets there within a minute).
v1::Job SubmitLongAndWaitRunning(client::Connection& connection) {
  const v1::Job job =
      SubmitJson(connection, SimulationSpec(1999, R"("track": {"harmonics": 200})"));
  const bool running = WatchUntil(
      connection, job.id(),
      [](const v1::JobEvent& e) {
        return e.has_state_change() && e.state_change().state() == v1::RUNNING;
      },
      std::chrono::seconds(60));
  return running ? job : v1::Job{};
}

TEST(ServiceDelete, FinishedJobLeavesTheStoreWithItsFiles) {
  const auto dir = MakeTempDir("delete");
  ServerProcess server(dir / "data");
  auto connection = server.Connect();
  const v1::Job job = RunToEnd(connection);
  const auto folder = server.data_dir() / "jobs" / job.id();
  ASSERT_TRUE(std::filesystem::exists(folder / "timeseries.csv"));

  const CliResult deleted = RunCli({"delete", job.id(), "--server", server.address(), "--json"});
  ASSERT_EQ(deleted.exit_code, 0) << deleted.err;
  EXPECT_EQ(deleted.out, "{\"deleted\":\"" + job.id() + "\",\"state\":\"SUCCEEDED\"}\n");
  EXPECT_EQ(GetStatus(connection, job.id()), grpc::StatusCode::NOT_FOUND);
  EXPECT_FALSE(std::filesystem::exists(folder));
  EXPECT_TRUE(ListIds(connection).empty());

  const CliResult again = RunCli({"delete", job.id(), "--server", server.address()});
  EXPECT_EQ(again.exit_code, 3);
  EXPECT_NE(again.err.find("NOT_FOUND"), std::string::npos) << again.err;
  const CliResult empty = RunCli({"delete", "", "--server", server.address()});
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("job_id"), std::string::npos) << empty.err;
}

TEST(ServiceDelete, RunningJobIsRefusedNamingItsState) {
  ServerProcess server(MakeTempDir("delete-running"), {"--workers", "1"});
  auto connection = server.Connect();
  const v1::Job running = SubmitLongAndWaitRunning(connection);
  ASSERT_FALSE(running.id().empty());
  const v1::Job queued = SubmitJson(connection, SimulationSpec(0.5));

  for (const auto& [id, state] : {std::pair{running.id(), "RUNNING"}, {queued.id(), "QUEUED"}}) {
    v1::DeleteJobRequest request;
    request.set_job_id(id);
    v1::Job job;
    auto context = connection.Context();
    const grpc::Status status = connection.stub().DeleteJob(context.get(), request, &job);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_NE(status.error_message().find(state), std::string::npos) << status.error_message();
  }
  const CliResult cli = RunCli({"delete", running.id(), "--server", server.address()});
  EXPECT_EQ(cli.exit_code, 2);
  EXPECT_NE(cli.err.find("RUNNING"), std::string::npos) << cli.err;
  EXPECT_TRUE(std::filesystem::exists(server.data_dir() / "jobs" / running.id()));

  client::CancelJob(connection, running.id());
  EXPECT_EQ(WaitForTerminalState(connection, running.id(), std::chrono::seconds(60)),
            v1::CANCELLED);
  EXPECT_EQ(WaitForTerminalState(connection, queued.id(), std::chrono::seconds(60)),
            v1::SUCCEEDED);
  const CliResult now = RunCli({"delete", running.id(), "--server", server.address()});
  EXPECT_EQ(now.exit_code, 0) << now.err;
  EXPECT_EQ(now.out, "deleted " + running.id() + " (CANCELLED)\n");
}

TEST(ServiceRetention, MaxJobsPrunesTheOldestFinishedAtStart) {
  const auto dir = MakeTempDir("retention");
  std::vector<std::string> ids;
  {
    ServerProcess server(dir / "data");
    auto connection = server.Connect();
    for (int i = 0; i < 3; ++i) ids.push_back(RunToEnd(connection).id());
    EXPECT_EQ(server.Terminate(), 0);
  }
  ServerProcess server(dir / "data", {"--max-jobs", "1"});
  auto connection = server.Connect();
  EXPECT_EQ(ListIds(connection), std::vector<std::string>{ids[2]});
  EXPECT_FALSE(std::filesystem::exists(server.data_dir() / "jobs" / ids[0]));
  EXPECT_FALSE(std::filesystem::exists(server.data_dir() / "jobs" / ids[1]));
  EXPECT_TRUE(std::filesystem::exists(server.data_dir() / "jobs" / ids[2]));
}

TEST(ServiceRetention, PeriodicPassKeepsARunningJob) {
  ServerProcess server(MakeTempDir("retention-periodic"),
                       {"--workers", "1", "--max-jobs", "1", "--prune-interval", "1"});
  auto connection = server.Connect();
  const std::string first = RunToEnd(connection).id();
  const v1::Job running = SubmitLongAndWaitRunning(connection);
  ASSERT_FALSE(running.id().empty());
  // Two jobs, one allowed: the finished one goes, the running one stays.
  ASSERT_TRUE(WaitUntil([&] { return ListIds(connection).size() == 1; }, std::chrono::seconds(60)));
  EXPECT_EQ(ListIds(connection), std::vector<std::string>{running.id()});
  EXPECT_EQ(GetStatus(connection, first), grpc::StatusCode::NOT_FOUND);
  client::CancelJob(connection, running.id());
  EXPECT_EQ(WaitForTerminalState(connection, running.id(), std::chrono::seconds(60)),
            v1::CANCELLED);
}

int RunServer(const std::vector<std::string>& args, std::string* err) {
  const auto dir = MakeTempDir("server-flags");
  std::string command = std::string(RAILSTAB_SERVER_BIN) + " --listen 127.0.0.1:0 --data " +
                        (dir / "data").string();
  for (const auto& arg : args) command += " '" + arg + "'";
  command += " 2>" + (dir / "err").string() + " >/dev/null";
  const int status = std::system(command.c_str());
  *err = ReadText(dir / "err");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ServiceRetention, BadFlagsNameTheFieldAndRange) {
  std::string err;
  EXPECT_NE(RunServer({"--max-jobs=-1"}, &err), 0);
  EXPECT_NE(err.find("--max-jobs"), std::string::npos) << err;
  EXPECT_NE(err.find("not in range 0 to 100000000"), std::string::npos) << err;
  EXPECT_NE(RunServer({"--retain-days=-2"}, &err), 0);
  EXPECT_NE(err.find("--retain-days"), std::string::npos) << err;
  EXPECT_NE(err.find("not in range 0"), std::string::npos) << err;
  EXPECT_NE(err.find("36500"), std::string::npos) << err;
  EXPECT_NE(RunServer({"--prune-interval=0"}, &err), 0);
  EXPECT_NE(err.find("--prune-interval"), std::string::npos) << err;
  EXPECT_NE(err.find("not in range 1 to 86400"), std::string::npos) << err;
}

// One ServerReflectionInfo exchange (list_services) with messages built
// from the descriptors the linked reflection library registers.
struct ReflectionAnswer {
  grpc::Status status;
  std::string text;  // the response in protobuf text form
};

ReflectionAnswer ListServices(client::Connection& connection) {
  // A reference into the reflection library, so that it is linked and its
  // message types are in the generated pool.
  static void (*volatile plugin)() = &grpc::reflection::InitProtoReflectionServerBuilderPlugin;
  (void)plugin;
  namespace pb = google::protobuf;
  const pb::DescriptorPool* pool = pb::DescriptorPool::generated_pool();
  const pb::Descriptor* request_type =
      pool->FindMessageTypeByName("grpc.reflection.v1alpha.ServerReflectionRequest");
  const pb::Descriptor* response_type =
      pool->FindMessageTypeByName("grpc.reflection.v1alpha.ServerReflectionResponse");
  if (!request_type || !response_type) return {grpc::Status(grpc::StatusCode::INTERNAL, "no descriptor"), ""};
  pb::DynamicMessageFactory factory;
  std::unique_ptr<pb::Message> request(factory.GetPrototype(request_type)->New());
  request->GetReflection()->SetString(request.get(), request_type->FindFieldByName("list_services"),
                                      "*");
  const std::string bytes = request->SerializeAsString();

  auto context = connection.Context(std::chrono::seconds(10));
  grpc::internal::RpcMethod method("/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo",
                                   grpc::internal::RpcMethod::BIDI_STREAMING);
  std::unique_ptr<grpc::ClientReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>> stream(
      grpc::internal::ClientReaderWriterFactory<grpc::ByteBuffer, grpc::ByteBuffer>::Create(
          connection.channel().get(), method, context.get()));
  grpc::Slice slice(bytes);
  grpc::ByteBuffer out(&slice, 1);
  stream->Write(out);
  stream->WritesDone();
  ReflectionAnswer answer;
  grpc::ByteBuffer in;
  while (stream->Read(&in)) {
    std::vector<grpc::Slice> slices;
    (void)in.Dump(&slices);
    std::string data;
    for (const auto& s : slices) data.append(reinterpret_cast<const char*>(s.begin()), s.size());
    std::unique_ptr<pb::Message> response(factory.GetPrototype(response_type)->New());
    response->ParseFromString(data);
    answer.text += response->DebugString();
  }
  answer.status = stream->Finish();
  return answer;
}

TEST(ServiceReflection, NeedsTheTokenWhenAuthIsOn) {
  const auto dir = MakeTempDir("reflection");
  WriteText(dir / "token", "s3cret-token\n");
  ServerProcess server(dir / "data", {"--token-file", (dir / "token").string()});

  auto anonymous = server.Connect();
  const ReflectionAnswer refused = ListServices(anonymous);
  EXPECT_EQ(refused.status.error_code(), grpc::StatusCode::UNAUTHENTICATED)
      << refused.status.error_message();
  EXPECT_EQ(refused.text.find("railstab.v1.JobService"), std::string::npos) << refused.text;
  EXPECT_NE(refused.text.find("error_code: 16"), std::string::npos) << refused.text;
  auto wrong_token = server.Connect("not-the-token");
  const ReflectionAnswer wrong = ListServices(wrong_token);
  EXPECT_EQ(wrong.status.error_code(), grpc::StatusCode::UNAUTHENTICATED);

  auto right = server.Connect("s3cret-token");
  const ReflectionAnswer listed = ListServices(right);
  EXPECT_TRUE(listed.status.ok()) << listed.status.error_message();
  EXPECT_NE(listed.text.find("railstab.v1.JobService"), std::string::npos) << listed.text;

  // Health stays open for probes.
  const CliResult health = RunCli({"health", "--server", server.address(), "--json"});
  EXPECT_EQ(health.exit_code, 0) << health.err;
  EXPECT_EQ(health.out, "{\"server\":\"" + server.address() + "\",\"status\":\"SERVING\"}\n");
}

TEST(ServiceReflection, OpenWithoutAuth) {
  ServerProcess server(MakeTempDir("reflection-open"));
  auto anonymous = server.Connect();
  const ReflectionAnswer listed = ListServices(anonymous);
  EXPECT_TRUE(listed.status.ok()) << listed.status.error_message();
  EXPECT_NE(listed.text.find("railstab.v1.JobService"), std::string::npos) << listed.text;
}

TEST(CliPlot, WritesPngAndSvgOfAFinishedJob) {
  const auto dir = MakeTempDir("plot");
  ServerProcess server(dir / "data");
  auto connection = server.Connect();
  const v1::Job job = RunToEnd(connection);

  const CliResult png = RunCli({"plot", job.id(), "--server", server.address(), "--out",
                                (dir / "a.png").string()});
  ASSERT_EQ(png.exit_code, 0) << png.err;
  EXPECT_EQ(ReadText(dir / "a.png").substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const CliResult svg = RunCli({"plot", job.id(), "--server", server.address(), "--out",
                                (dir / "a.svg").string()});
  ASSERT_EQ(svg.exit_code, 0) << svg.err;
  EXPECT_NE(ReadText(dir / "a.svg").find("<svg"), std::string::npos);

  const CliResult bad = RunCli({"plot", job.id(), "--server", server.address(), "--out",
                                (dir / "a.pdf").string()});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--out"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find(".png or .svg"), std::string::npos) << bad.err;

  const CliResult fetched = RunCli({"fetch", job.id(), "--server", server.address(), "--out",
                                    (dir / "files").string(), "--json"});
  ASSERT_EQ(fetched.exit_code, 0) << fetched.err;
  EXPECT_EQ(fetched.out.rfind("{\"job_id\":\"" + job.id() + "\",\"files\":[", 0), 0u)
      << fetched.out;
  EXPECT_NE(fetched.out.find((dir / "files" / "timeseries.csv").string()), std::string::npos);
}

}  // namespace
}  // namespace railstab::testing
