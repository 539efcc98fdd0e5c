#include "runner/checkpointing_context.h"

namespace railstab::jobs {

std::optional<std::string> CheckpointingJobContext::LoadCheckpoint() {
  auto stored = store_.GetCheckpoint(job_.id());
  if (!stored) return std::nullopt;
  return std::move(stored->data);
}

void CheckpointingJobContext::SaveCheckpoint(std::int64_t step, std::string checkpoint,
                                             std::vector<v1::JobEvent> events) {
  const StoredCheckpoint stored{step, std::move(checkpoint)};
  const v1::Progress* progress = nullptr;
  for (const v1::JobEvent& event : events) {
    if (event.has_progress()) progress = &event.progress();
  }
  const double fraction = progress ? progress->fraction() : -1;
  const double eta = progress ? progress->eta_s() : 0;
  job_.Commit(
      [&](v1::Job& record) {
        if (fraction < 0) return;
        record.set_progress(fraction);
        record.set_eta_s(eta);
      },
      std::move(events), &stored);
}

}  // namespace railstab::jobs
