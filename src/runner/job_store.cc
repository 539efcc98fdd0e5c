#include "runner/job_store.h"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include "core/errors.h"
#include "runner/job_errors.h"
#include "runner/sqlite_db.h"

namespace railstab::jobs {
namespace {

constexpr std::string_view kSchema = R"sql(
CREATE TABLE IF NOT EXISTS jobs (
  seq    INTEGER PRIMARY KEY AUTOINCREMENT,
  id     TEXT NOT NULL UNIQUE,
  kind   TEXT NOT NULL,
  state  INTEGER NOT NULL,
  record BLOB NOT NULL,
  spec   BLOB NOT NULL
);
CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state);
CREATE TABLE IF NOT EXISTS events (
  job_id   TEXT NOT NULL,
  sequence INTEGER NOT NULL,
  event    BLOB NOT NULL,
  PRIMARY KEY (job_id, sequence)
) WITHOUT ROWID;
CREATE TABLE IF NOT EXISTS checkpoints (
  job_id TEXT PRIMARY KEY,
  step   INTEGER NOT NULL,
  data   BLOB NOT NULL
) WITHOUT ROWID;
)sql";

std::string Serialize(const google::protobuf::Message& message) {
  std::string bytes;
  if (!message.SerializeToString(&bytes)) throw StoreError("cannot serialise a job record");
  return bytes;
}

template <class Message>
Message Parse(const std::string& bytes) {
  Message message;
  if (!message.ParseFromString(bytes)) throw StoreError("corrupt record in job store");
  return message;
}

std::string Placeholders(std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) out += i ? ",?" : "?";
  return out;
}

void InsertEvent(SqliteDb& db, const v1::JobEvent& event) {
  SqliteStatement(db.handle(), "INSERT INTO events (job_id, sequence, event) VALUES (?, ?, ?)")
      .Bind(1, event.job_id())
      .Bind(2, static_cast<std::int64_t>(event.sequence()))
      .BindBlob(3, Serialize(event))
      .Run();
}

}  // namespace

JobStore::JobStore(const std::filesystem::path& data_dir) : data_dir_(data_dir) {
  std::filesystem::create_directories(data_dir_ / "jobs");
  write_db_ = std::make_unique<SqliteDb>(data_dir_ / "railstab.db");
  write_db_->Exec(kSchema);
  read_db_ = std::make_unique<SqliteDb>(data_dir_ / "railstab.db");
}

JobStore::~JobStore() = default;

std::filesystem::path JobStore::JobFolder(std::string_view id) const {
  return data_dir_ / "jobs" / std::string(id);
}

void JobStore::CreateJob(const v1::Job& job, const v1::JobSpec& spec, const v1::JobEvent& event) {
  std::error_code error;
  std::filesystem::create_directories(JobFolder(job.id()), error);
  if (error) throw StoreError("cannot create the job folder: " + error.message());
  v1::Job record = job;
  record.clear_spec();
  std::lock_guard lock(write_mutex_);
  if (write_fault_ && write_fault_(job.id())) {
    throw StoreError("sqlite: injected write fault for job " + job.id());
  }
  SqliteTransaction tx(*write_db_);
  SqliteStatement(write_db_->handle(),
                  "INSERT INTO jobs (id, kind, state, record, spec) VALUES (?, ?, ?, ?, ?)")
      .Bind(1, job.id())
      .Bind(2, job.kind())
      .Bind(3, static_cast<std::int64_t>(job.state()))
      .BindBlob(4, Serialize(record))
      .BindBlob(5, Serialize(spec))
      .Run();
  InsertEvent(*write_db_, event);
  tx.Commit();
}

void JobStore::UpdateJob(const v1::Job& job, const std::vector<v1::JobEvent>& events,
                         const StoredCheckpoint* checkpoint) {
  JobWrite write{job, events, std::nullopt};
  if (checkpoint) write.checkpoint = *checkpoint;
  WriteBatch({write});
}

void JobStore::WriteBatch(const std::vector<JobWrite>& writes) {
  if (writes.empty()) return;
  std::lock_guard lock(write_mutex_);
  SqliteTransaction tx(*write_db_);
  for (const JobWrite& write : writes) {
    const v1::Job& job = write.record;
    if (write_fault_ && write_fault_(job.id())) {
      throw StoreError("sqlite: injected write fault for job " + job.id());
    }
    v1::Job record = job;
    record.clear_spec();
    SqliteStatement(write_db_->handle(), "UPDATE jobs SET state = ?, record = ? WHERE id = ?")
        .Bind(1, static_cast<std::int64_t>(job.state()))
        .BindBlob(2, Serialize(record))
        .Bind(3, job.id())
        .Run();
    for (const v1::JobEvent& event : write.events) InsertEvent(*write_db_, event);
    if (write.checkpoint) {
      SqliteStatement(write_db_->handle(),
                      "INSERT OR REPLACE INTO checkpoints (job_id, step, data) VALUES (?, ?, ?)")
          .Bind(1, job.id())
          .Bind(2, write.checkpoint->step)
          .BindBlob(3, write.checkpoint->data)
          .Run();
    }
    const v1::JobState state = job.state();
    if (state == v1::SUCCEEDED || state == v1::FAILED || state == v1::CANCELLED) {
      SqliteStatement(write_db_->handle(), "DELETE FROM checkpoints WHERE job_id = ?")
          .Bind(1, job.id())
          .Run();
    }
  }
  tx.Commit();
}

void JobStore::SetWriteFaultForTesting(std::function<bool(std::string_view job_id)> fault) {
  std::lock_guard lock(write_mutex_);
  write_fault_ = std::move(fault);
}

std::optional<StoredCheckpoint> JobStore::GetCheckpoint(std::string_view id) const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(),
                         "SELECT step, data FROM checkpoints WHERE job_id = ?");
  select.Bind(1, id);
  if (!select.Step()) return std::nullopt;
  return StoredCheckpoint{select.Int(0), select.Blob(1)};
}

std::optional<v1::Job> JobStore::GetJob(std::string_view id, bool include_spec) const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(), "SELECT record, spec FROM jobs WHERE id = ?");
  select.Bind(1, id);
  if (!select.Step()) return std::nullopt;
  v1::Job job = Parse<v1::Job>(select.Blob(0));
  if (include_spec) *job.mutable_spec() = Parse<v1::JobSpec>(select.Blob(1));
  return job;
}

std::optional<v1::JobSpec> JobStore::GetSpec(std::string_view id) const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(), "SELECT spec FROM jobs WHERE id = ?");
  select.Bind(1, id);
  if (!select.Step()) return std::nullopt;
  return Parse<v1::JobSpec>(select.Blob(0));
}

ListPage JobStore::ListJobs(const ListQuery& query) const {
  std::int64_t after = 0;
  if (!query.page_token.empty()) {
    try {
      std::size_t used = 0;
      after = std::stoll(query.page_token, &used);
      if (used != query.page_token.size() || after < 0) throw std::invalid_argument("token");
    } catch (const std::exception&) {
      throw InvalidArgument("page_token is not a token this server returned");
    }
  }
  const int page_size = std::clamp(query.page_size <= 0 ? 50 : query.page_size, 1, 500);
  std::string sql = "SELECT seq, record FROM jobs WHERE seq > ?";
  if (!query.states.empty()) sql += " AND state IN (" + Placeholders(query.states.size()) + ")";
  if (!query.kinds.empty()) sql += " AND kind IN (" + Placeholders(query.kinds.size()) + ")";
  sql += " ORDER BY seq LIMIT ?";

  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(), sql);
  int index = 1;
  select.Bind(index++, after);
  for (v1::JobState state : query.states) select.Bind(index++, static_cast<std::int64_t>(state));
  for (const std::string& kind : query.kinds) select.Bind(index++, kind);
  select.Bind(index, static_cast<std::int64_t>(page_size) + 1);
  ListPage page;
  std::int64_t last_seq = 0;
  while (select.Step()) {
    if (static_cast<int>(page.jobs.size()) == page_size) {
      page.next_page_token = std::to_string(last_seq);
      break;
    }
    last_seq = select.Int(0);
    page.jobs.push_back(Parse<v1::Job>(select.Blob(1)));
  }
  return page;
}

std::vector<JobStore::KindStateCount> JobStore::CountJobs() const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(),
                         "SELECT kind, state, COUNT(*) FROM jobs GROUP BY kind, state");
  std::vector<KindStateCount> counts;
  while (select.Step()) {
    counts.push_back({select.Text(0), static_cast<v1::JobState>(select.Int(1)), select.Int(2)});
  }
  return counts;
}

std::vector<std::string> JobStore::JobIdsInState(v1::JobState state) const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(), "SELECT id FROM jobs WHERE state = ? ORDER BY seq");
  select.Bind(1, static_cast<std::int64_t>(state));
  std::vector<std::string> ids;
  while (select.Step()) ids.push_back(select.Text(0));
  return ids;
}

std::optional<v1::Job> JobStore::DeleteJob(std::string_view id) {
  v1::Job job;
  {
    std::lock_guard lock(write_mutex_);
    SqliteTransaction tx(*write_db_);
    SqliteStatement select(write_db_->handle(), "SELECT record FROM jobs WHERE id = ?");
    select.Bind(1, id);
    if (!select.Step()) return std::nullopt;
    job = Parse<v1::Job>(select.Blob(0));
    if (job.state() == v1::QUEUED || job.state() == v1::RUNNING) {
      throw FailedPrecondition(fmt::format("job {} is {}: only a finished job can be deleted "
                                           "(cancel it first)",
                                           id, v1::JobState_Name(job.state())));
    }
    for (const char* sql : {"DELETE FROM events WHERE job_id = ?",
                            "DELETE FROM checkpoints WHERE job_id = ?",
                            "DELETE FROM jobs WHERE id = ?"}) {
      SqliteStatement(write_db_->handle(), sql).Bind(1, id).Run();
    }
    tx.Commit();
  }
  std::error_code error;
  std::filesystem::remove_all(JobFolder(id), error);
  if (error) {
    throw StoreError(fmt::format("job {} deleted, but not its folder: {}", id, error.message()));
  }
  return job;
}

std::vector<JobStore::FinishedJob> JobStore::FinishedJobs() const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(),
                         "SELECT record FROM jobs WHERE state IN (?, ?, ?, ?) ORDER BY seq");
  int index = 1;
  for (v1::JobState state : {v1::SUCCEEDED, v1::FAILED, v1::CANCELLED, v1::INTERRUPTED}) {
    select.Bind(index++, static_cast<std::int64_t>(state));
  }
  std::vector<FinishedJob> jobs;
  while (select.Step()) {
    const v1::Job job = Parse<v1::Job>(select.Blob(0));
    jobs.push_back({job.id(), job.has_finished_at() ? job.finished_at().seconds()
                                                    : job.created_at().seconds()});
  }
  return jobs;
}

std::int64_t JobStore::JobCount() const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(), "SELECT COUNT(*) FROM jobs");
  return select.Step() ? select.Int(0) : 0;
}

std::vector<v1::JobEvent> JobStore::ReadEvents(std::string_view id, std::uint64_t from_sequence,
                                               std::size_t limit) const {
  std::lock_guard lock(read_mutex_);
  SqliteStatement select(read_db_->handle(),
                         "SELECT event FROM events WHERE job_id = ? AND sequence >= ? "
                         "ORDER BY sequence LIMIT ?");
  select.Bind(1, id)
      .Bind(2, static_cast<std::int64_t>(from_sequence))
      .Bind(3, static_cast<std::int64_t>(limit));
  std::vector<v1::JobEvent> events;
  while (select.Step()) events.push_back(Parse<v1::JobEvent>(select.Blob(0)));
  return events;
}

}  // namespace railstab::jobs
