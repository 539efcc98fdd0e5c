#include "runner/job_context.h"

#include <algorithm>

namespace railstab::jobs {

RunnerJobContext::RunnerJobContext(ActiveJob& job, std::filesystem::path folder,
                                   StreamOptions options)
    : job_(job), folder_(std::move(folder)), options_(options) {
  control_.cancel = &job_.cancel;
  control_.emergency_stop = &job_.emergency_stop;
  control_.on_progress = [this](double fraction) { OnProgress(fraction); };
  control_.on_series = [this](const TimeSeries& series, std::size_t total_rows) {
    StreamTimeSeries(series, total_rows);
  };
}

void RunnerJobContext::OnProgress(double fraction) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  const auto now = std::chrono::steady_clock::now();
  const bool done = fraction >= 1 && last_progress_ < 1;
  if (!done && (fraction - last_progress_ < 0.01 ||
                now - last_progress_time_ < std::chrono::milliseconds(50))) {
    return;
  }
  last_progress_ = fraction;
  last_progress_time_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double eta = fraction > 0 ? elapsed * (1 - fraction) / fraction : 0;
  v1::JobEvent event;
  v1::Progress* progress = event.mutable_progress();
  progress->set_fraction(fraction);
  progress->set_eta_s(eta);
  progress->set_elapsed_s(elapsed);
  job_.Commit(
      [&](v1::Job& record) {
        record.set_progress(fraction);
        record.set_eta_s(eta);
      },
      {std::move(event)});
}

void RunnerJobContext::Log(std::string_view level, std::string_view text) {
  v1::JobEvent event;
  event.mutable_log()->set_level(std::string(level));
  event.mutable_log()->set_text(std::string(text));
  job_.Commit({}, {std::move(event)});
}

void RunnerJobContext::StreamTimeSeries(const TimeSeries& series, std::size_t total_rows) {
  const std::size_t rows = series.rows();
  const std::size_t max_rows = std::max<std::size_t>(1, options_.max_rows);
  const std::size_t stride = std::max<std::size_t>(1, (total_rows + max_rows - 1) / max_rows);
  std::vector<v1::JobEvent> events;
  v1::TimeHistoryChunk* chunk = nullptr;
  for (; next_row_ < rows; next_row_ += stride) {
    if (!chunk || static_cast<std::size_t>(chunk->rows_size()) >= options_.chunk_rows) {
      chunk = events.emplace_back().mutable_time_history();
      for (const std::string& column : series.columns) chunk->add_columns(column);
      chunk->set_first_sample(next_row_);
      chunk->set_stride(static_cast<uint32_t>(stride));
    }
    auto* row = chunk->add_rows();
    for (const auto& column : series.values) row->add_values(column[next_row_]);
  }
  if (!events.empty()) job_.Commit({}, std::move(events));
}

void RunnerJobContext::Publish(v1::JobEvent event) { job_.Commit({}, {std::move(event)}); }

void RunnerJobContext::StreamParetoFront(const v1::ParetoFront& front) {
  v1::JobEvent event;
  *event.mutable_pareto_front() = front;
  job_.Commit({}, {std::move(event)});
}

void RunnerJobContext::WriteResultFile(std::string_view name, const FileWriter& write) {
  WriteFileAtomically(folder_ / std::string(name), write);
}

void RunnerJobContext::SetSummary(const v1::Summary& summary) { summary_ = summary; }

}  // namespace railstab::jobs
