#include "http_dashboard.h"

#include <arpa/inet.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <fstream>
#include <optional>
#include <stdexcept>

#include <google/protobuf/util/json_util.h>
#include <httplib.h>
#include <spdlog/spdlog.h>

#include "adapter/json_text.h"
#include "railstab/v1/job_state.h"
#include "runner/event_feed.h"
#include "runner/job_errors.h"

namespace railstab::server {
namespace {

using jobs::JsonString;

constexpr std::size_t kListedJobs = 200;         // newest jobs in /api/jobs
constexpr std::size_t kWritesPerPump = 64;       // events written between reads
constexpr auto kKeepAlive = std::chrono::seconds(15);
constexpr auto kListFallback = std::chrono::seconds(1);  // submits bypass the writer
constexpr auto kListMinGap = std::chrono::milliseconds(200);

std::string Json(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.always_print_primitive_fields = true;
  std::string out;
  if (!google::protobuf::util::MessageToJsonString(message, &out, options).ok()) return "null";
  return out;
}

void Error(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content("{\"error\":" + JsonString(message) + "}", "application/json");
}

// Events a slow client may lose: each is superseded by a later one of its
// kind, or is a decimated view of a result file.
bool Droppable(const v1::JobEvent& event) {
  return event.has_time_history() || event.has_hil_telemetry() || event.has_hil_timing() ||
         event.has_progress();
}

std::string SseMessage(const std::string& event, const std::string& data, std::uint64_t id = 0) {
  std::string out;
  if (id) out += "id: " + std::to_string(id) + "\n";
  out += "event: " + event + "\ndata: " + data + "\n\n";
  return out;
}

bool Write(httplib::DataSink& sink, const std::string& text) {
  return sink.write(text.data(), text.size());
}

std::filesystem::path DefaultWebDir() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path("web") : exe.parent_path() / "web";
}

const char* kNoPage = R"(<!doctype html><meta charset="utf-8"><title>railstab</title>
<p>railstab-server: the dashboard's files are not installed next to this binary
(see --http-web and docs/dashboard.md). The API (/api/jobs), the event streams
(/events) and /metrics work without them.</p>)";

// The newest kListedJobs jobs, oldest first, without summaries and files.
std::string JobListJson(const jobs::JobStore& store, const jobs::JobRunner& runner) {
  std::deque<v1::Job> newest;
  jobs::ListQuery query;
  query.page_size = 500;
  for (;;) {
    jobs::ListPage page = store.ListJobs(query);
    for (v1::Job& job : page.jobs) {
      job.clear_summary();
      job.clear_result_files();
      newest.push_back(std::move(job));
      if (newest.size() > kListedJobs) newest.pop_front();
    }
    if (page.next_page_token.empty()) break;
    query.page_token = page.next_page_token;
  }
  std::string out = "{\"queued\":" + std::to_string(runner.queued()) +
                    ",\"running\":" + std::to_string(runner.running()) + ",\"jobs\":[";
  for (std::size_t i = 0; i < newest.size(); ++i) {
    if (i) out += ',';
    out += Json(newest[i]);
  }
  return out + "]}";
}

// One /events stream.
struct JobStream {
  std::shared_ptr<jobs::EventFeed> feed;
  std::deque<v1::JobEvent> buffer;  // read, not yet written
  std::uint64_t dropped = 0;        // dropped and not yet announced
  bool ended = false;
};

}  // namespace

void CheckHttpListen(const std::string& listen, bool allow_public) {
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos || colon + 1 == listen.size()) {
    throw std::invalid_argument("--http wants HOST:PORT, got '" + listen + "'");
  }
  std::string host = listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  const std::string port = listen.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 ||
      std::stoi(port) > 65535) {
    throw std::invalid_argument("--http: bad port '" + port + "'");
  }
  in_addr v4{};
  in6_addr v6{};
  bool loopback = host == "localhost";
  if (inet_pton(AF_INET, host.c_str(), &v4) == 1) {
    loopback = (ntohl(v4.s_addr) >> 24) == 127;
  } else if (inet_pton(AF_INET6, host.c_str(), &v6) == 1) {
    loopback = IN6_IS_ADDR_LOOPBACK(&v6);
  } else if (!loopback) {
    throw std::invalid_argument("--http: host '" + host + "' is not an IP address or localhost");
  }
  if (!loopback && !allow_public) {
    throw std::invalid_argument("--http " + listen +
                                " is not a loopback address; add --http-public to serve the "
                                "dashboard beyond this machine (use a token and TLS in front)");
  }
}

HttpDashboard::HttpDashboard(HttpOptions options, const jobs::JobStore& store, jobs::EventHub& hub,
                             jobs::JobRunner& runner, ServerMetrics& metrics, TokenAuth auth)
    : options_(std::move(options)),
      store_(store),
      hub_(hub),
      runner_(runner),
      metrics_(metrics),
      auth_(std::move(auth)) {
  if (options_.web_dir.empty()) options_.web_dir = DefaultWebDir();
}

HttpDashboard::~HttpDashboard() { Stop(); }

void HttpDashboard::NotifyChange() {
  {
    std::lock_guard lock(mutex_);
    ++change_count_;
  }
  changed_.notify_all();
}

bool HttpDashboard::Authorized(const void* request) const {
  if (!auth_.enabled()) return true;
  const auto& req = *static_cast<const httplib::Request*>(request);
  const std::string header = req.get_header_value("Authorization");
  constexpr std::string_view kBearer = "Bearer ";
  if (header.size() > kBearer.size() && std::string_view(header).substr(0, kBearer.size()) == kBearer) {
    return auth_.Matches(std::string_view(header).substr(kBearer.size()));
  }
  if (req.has_param("token")) return auth_.Matches(req.get_param_value("token"));
  return false;
}

void HttpDashboard::Start() {
  CheckHttpListen(options_.listen, options_.allow_public);
  server_ = std::make_unique<httplib::Server>();
  const std::size_t threads = options_.max_streams + 8;  // streams + page and API requests
  server_->new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
  server_->set_keep_alive_timeout(2);
  Routes();

  const auto colon = options_.listen.rfind(':');
  std::string host = options_.listen.substr(0, colon);
  if (host.size() >= 2 && host.front() == '[') host = host.substr(1, host.size() - 2);
  const int port = std::stoi(options_.listen.substr(colon + 1));
  if (port == 0) {
    port_ = server_->bind_to_any_port(host);
    if (port_ < 0) port_ = 0;
  } else if (server_->bind_to_port(host, port)) {
    port_ = port;
  }
  if (port_ == 0) throw std::runtime_error("cannot listen on --http " + options_.listen);
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  spdlog::info("dashboard on http://{}:{}/ (files {}{})", host, port_, options_.web_dir.string(),
               auth_.enabled() ? ", token required" : "");
}

void HttpDashboard::Stop() {
  if (!server_) return;
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return;
    stopping_ = true;
  }
  changed_.notify_all();
  server_->stop();
  if (thread_.joinable()) thread_.join();
}

void HttpDashboard::Routes() {
  httplib::Server& svr = *server_;

  svr.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    metrics_.http_requests.fetch_add(1, std::memory_order_relaxed);
    if (Authorized(&req)) return httplib::Server::HandlerResponse::Unhandled;
    metrics_.http_unauthorized.fetch_add(1, std::memory_order_relaxed);
    res.set_header("WWW-Authenticate", "Bearer");
    Error(res, 401, "this server needs its token: 'Authorization: Bearer <token>' or ?token=");
    return httplib::Server::HandlerResponse::Handled;
  });

  if (std::filesystem::is_directory(options_.web_dir)) {
    svr.set_mount_point("/", options_.web_dir.string());
  }
  svr.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(kNoPage, "text/html; charset=utf-8");
  });

  svr.Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    try {
      res.set_content(metrics_.Render(store_, runner_, hub_), "text/plain; version=0.0.4; charset=utf-8");
    } catch (const std::exception& e) {
      Error(res, 503, e.what());
    }
  });

  svr.Get("/api/jobs", [this](const httplib::Request&, httplib::Response& res) {
    try {
      res.set_content(JobListJson(store_, runner_), "application/json");
    } catch (const std::exception& e) {
      Error(res, 503, e.what());
    }
  });

  svr.Get(R"(/api/jobs/([A-Za-z0-9_-]+))", [this](const httplib::Request& req, httplib::Response& res) {
    try {
      auto job = store_.GetJob(req.matches[1].str());
      if (!job) return Error(res, 404, "no job with id '" + req.matches[1].str() + "'");
      res.set_content(Json(*job), "application/json");
    } catch (const std::exception& e) {
      Error(res, 503, e.what());
    }
  });

  svr.Get(R"(/api/jobs/([A-Za-z0-9_-]+)/files/([^/]+))",
          [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.matches[1].str();
    const std::string name = req.matches[2].str();
    std::optional<v1::Job> job;
    try {
      job = store_.GetJob(id);
    } catch (const std::exception& e) {
      return Error(res, 503, e.what());
    }
    if (!job) return Error(res, 404, "no job with id '" + id + "'");
    if (!v1::IsTerminal(job->state())) {
      return Error(res, 409, "job " + id + " is " + v1::JobState_Name(job->state()) +
                                 "; its files can be fetched once it has finished");
    }
    const auto& files = job->result_files();
    auto file = std::find_if(files.begin(), files.end(), [&](const v1::ResultFile& f) { return f.name() == name; });
    if (file == files.end()) return Error(res, 404, "job " + id + " has no result file '" + name + "'");
    auto in = std::make_shared<std::ifstream>(store_.JobFolder(id) / name, std::ios::binary);
    if (!*in) return Error(res, 404, "cannot open result file '" + name + "'");
    const bool text = name.ends_with(".csv") || name.ends_with(".json") || name.ends_with(".txt");
    res.set_header("Content-Disposition", "attachment; filename=\"" + name + "\"");
    res.set_content_provider(
        file->size_bytes(), text ? "text/plain; charset=utf-8" : "application/octet-stream",
        [in](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
          std::string chunk(std::min<std::size_t>(length, 1 << 16), '\0');
          in->seekg(static_cast<std::streamoff>(offset));
          in->read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
          const auto n = static_cast<std::size_t>(in->gcount());
          return n > 0 && sink.write(chunk.data(), n);
        });
  });

  // The job list as a stream: a snapshot whenever something was stored
  // (at most every kListMinGap), and at least every kListFallback (a submit
  // or the cancel of a queued job does not pass the store writer).
  svr.Get("/events/jobs", [this](const httplib::Request&, httplib::Response& res) {
    if (metrics_.sse_streams.fetch_add(1) >= static_cast<std::int64_t>(options_.max_streams)) {
      metrics_.sse_streams.fetch_sub(1);
      return Error(res, 503, "too many event streams");
    }
    auto last = std::make_shared<std::string>();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, last](std::size_t, httplib::DataSink& sink) {
          std::unique_lock lock(mutex_);
          if (stopping_) return false;
          const std::uint64_t seen = change_count_;
          lock.unlock();
          std::string list;
          try {
            list = JobListJson(store_, runner_);
          } catch (const std::exception& e) {
            spdlog::warn("dashboard: job list: {}", e.what());
            return false;
          }
          if (list != *last) {
            if (!Write(sink, SseMessage("jobs", list))) return false;
            *last = std::move(list);
          } else if (!Write(sink, ": keep-alive\n\n")) {
            return false;
          }
          lock.lock();
          changed_.wait_for(lock, kListMinGap, [&] { return stopping_; });
          changed_.wait_for(lock, kListFallback, [&] { return stopping_ || change_count_ != seen; });
          return !stopping_;
        },
        [this](bool) { metrics_.sse_streams.fetch_sub(1); });
  });

  // One job's events: history, then live; ends after the terminal state.
  svr.Get("/events", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string id = req.get_param_value("job");
    if (id.empty()) return Error(res, 400, "/events needs ?job=ID");
    std::uint64_t from = 1;
    try {
      if (req.has_header("Last-Event-ID")) {
        from = std::stoull(req.get_header_value("Last-Event-ID")) + 1;  // EventSource reconnect
      } else if (req.has_param("from")) {
        from = std::stoull(req.get_param_value("from"));
      }
      if (!store_.GetJob(id)) return Error(res, 404, "no job with id '" + id + "'");
    } catch (const std::invalid_argument&) {
      return Error(res, 400, "from / Last-Event-ID must be a sequence number");
    } catch (const std::exception& e) {
      return Error(res, 503, e.what());
    }
    if (metrics_.sse_streams.fetch_add(1) >= static_cast<std::int64_t>(options_.max_streams)) {
      metrics_.sse_streams.fetch_sub(1);
      return Error(res, 503, "too many event streams");
    }
    auto stream = std::make_shared<JobStream>();
    stream->feed = std::make_shared<jobs::EventFeed>(store_, hub_, id, std::max<std::uint64_t>(from, 1),
                                                     [this] { NotifyChange(); });
    stream->feed->Start();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, stream](std::size_t, httplib::DataSink& sink) {
          std::unique_lock lock(mutex_);
          if (stopping_) return false;
          const std::uint64_t seen = change_count_;
          lock.unlock();
          // Read what is stored, dropping the oldest droppable events when
          // the client is more than stream_buffer events behind.
          const std::size_t bound = std::max<std::size_t>(1, options_.stream_buffer);
          try {
            for (std::size_t reads = 0; !stream->ended && reads < 4 * bound; ++reads) {
              jobs::EventFeed::Result next = stream->feed->Next();
              if (next.status == jobs::EventFeed::Status::kWait) break;
              if (next.status == jobs::EventFeed::Status::kEnd) {
                stream->ended = true;
                break;
              }
              stream->buffer.push_back(std::move(next.event));
              if (stream->buffer.size() > bound) {
                auto victim = std::find_if(stream->buffer.begin(), stream->buffer.end(), Droppable);
                if (victim != stream->buffer.end()) {
                  stream->buffer.erase(victim);
                  ++stream->dropped;
                  metrics_.sse_dropped.fetch_add(1, std::memory_order_relaxed);
                }
              }
            }
          } catch (const std::exception& e) {
            spdlog::warn("dashboard: events: {}", e.what());
            return false;  // the client reconnects with Last-Event-ID
          }
          if (stream->dropped) {
            if (!Write(sink, SseMessage("dropped", "{\"count\":" + std::to_string(stream->dropped) + "}"))) {
              return false;
            }
            stream->dropped = 0;
          }
          for (std::size_t n = 0; n < kWritesPerPump && !stream->buffer.empty(); ++n) {
            const v1::JobEvent& event = stream->buffer.front();
            if (!Write(sink, SseMessage("job", Json(event), event.sequence()))) return false;
            stream->buffer.pop_front();
          }
          if (!stream->buffer.empty()) return true;
          if (stream->ended) {
            Write(sink, SseMessage("end", "{}"));
            sink.done();
            return true;
          }
          lock.lock();
          if (!changed_.wait_for(lock, kKeepAlive, [&] { return stopping_ || change_count_ != seen; })) {
            lock.unlock();
            return Write(sink, ": keep-alive\n\n");
          }
          return !stopping_;
        },
        [this, stream](bool) {
          stream->feed->Stop();
          metrics_.sse_streams.fetch_sub(1);
        });
  });
}

}  // namespace railstab::server
