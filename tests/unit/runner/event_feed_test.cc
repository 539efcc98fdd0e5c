// The watcher feed: history then live, no gaps or duplicates, bounded
// buffer that falls back to the store when a consumer is slow.
#include "runner/event_feed.h"

#include <filesystem>

#include <gtest/gtest.h>

namespace railstab::jobs {
namespace {

class EventFeedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("railstab-feed-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    store_ = std::make_unique<JobStore>(dir_);
    v1::Job job;
    job.set_id("j");
    job.set_state(v1::QUEUED);
    job.set_last_sequence(1);
    store_->CreateJob(job, {}, Event(1));
    record_ = job;
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  v1::JobEvent Event(std::uint64_t sequence, v1::JobState state = v1::RUNNING) {
    v1::JobEvent event;
    event.set_job_id("j");
    event.set_sequence(sequence);
    event.mutable_state_change()->set_state(sequence == 1 ? v1::QUEUED : state);
    return event;
  }
  // Stores then publishes, like the runner.
  void Emit(std::uint64_t sequence, v1::JobState state = v1::RUNNING) {
    record_.set_last_sequence(sequence);
    record_.set_state(state);
    store_->UpdateJob(record_, {Event(sequence, state)});
    hub_.Publish(Event(sequence, state));
  }

  std::filesystem::path dir_;
  std::unique_ptr<JobStore> store_;
  EventHub hub_;
  v1::Job record_;
};

TEST_F(EventFeedTest, HistoryThenLiveWithoutGapsOrDuplicates) {
  Emit(2);
  int wakes = 0;
  auto feed = std::make_shared<EventFeed>(*store_, hub_, "j", 1, [&] { ++wakes; });
  feed->Start();
  EXPECT_EQ(feed->Next().event.sequence(), 1u);
  Emit(3);  // live, while history is still being read
  EXPECT_EQ(feed->Next().event.sequence(), 2u);
  EXPECT_EQ(feed->Next().event.sequence(), 3u);
  EXPECT_EQ(feed->Next().status, EventFeed::Status::kWait);
  EXPECT_EQ(wakes, 0);
  Emit(4, v1::SUCCEEDED);
  EXPECT_EQ(wakes, 1);
  const auto last = feed->Next();
  EXPECT_EQ(last.event.sequence(), 4u);
  EXPECT_EQ(feed->Next().status, EventFeed::Status::kEnd);
  feed->Stop();
  EXPECT_EQ(hub_.SubscriberCount(), 0u);
}

TEST_F(EventFeedTest, SlowConsumerKeepsABoundedBufferAndMissesNothing) {
  EventFeed::Options options;
  options.live_capacity = 4;
  options.batch_size = 3;
  auto feed = std::make_shared<EventFeed>(*store_, hub_, "j", 1, [] {}, options);
  feed->Start();
  for (std::uint64_t s = 2; s <= 50; ++s) Emit(s);
  Emit(51, v1::SUCCEEDED);
  EXPECT_LE(feed->buffered(), 4u);
  std::uint64_t expected = 1;
  for (;;) {
    const auto next = feed->Next();
    if (next.status == EventFeed::Status::kEnd) break;
    ASSERT_EQ(next.status, EventFeed::Status::kEvent);
    EXPECT_EQ(next.event.sequence(), expected++);
    EXPECT_LE(feed->buffered(), 4u + 3u);
  }
  EXPECT_EQ(expected, 52u);
  feed->Stop();
}

TEST_F(EventFeedTest, ResumesFromASequenceAndEndsPastTheLastOfAFinishedJob) {
  for (std::uint64_t s = 2; s <= 5; ++s) Emit(s, s == 5 ? v1::FAILED : v1::RUNNING);
  auto tail = std::make_shared<EventFeed>(*store_, hub_, "j", 4, [] {});
  tail->Start();
  EXPECT_EQ(tail->Next().event.sequence(), 4u);
  EXPECT_EQ(tail->Next().event.sequence(), 5u);
  EXPECT_EQ(tail->Next().status, EventFeed::Status::kEnd);
  tail->Stop();
  auto beyond = std::make_shared<EventFeed>(*store_, hub_, "j", 9, [] {});
  beyond->Start();
  EXPECT_EQ(beyond->Next().status, EventFeed::Status::kEnd);
  beyond->Stop();
}

}  // namespace
}  // namespace railstab::jobs
