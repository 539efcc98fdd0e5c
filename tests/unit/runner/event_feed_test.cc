// The watcher feed: history then live, no gaps or duplicates, bounded
// memory, a stuck watcher never slows the job, and Stop() against a wake.
#include "runner/event_feed.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <thread>

#include <unistd.h>

#include <gtest/gtest.h>

namespace railstab::jobs {
namespace {

using namespace std::chrono_literals;

// Counts wakes; lets a consumer wait for the next one.
struct Wakes {
  std::mutex mutex;
  std::condition_variable cv;
  int count = 0;
  void Wake() {
    std::lock_guard lock(mutex);
    ++count;
    cv.notify_all();
  }
  bool WaitAbove(int n) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, 30s, [&] { return count > n; });
  }
};

class EventFeedTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("railstab-feed-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "-" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir_);
    store_ = std::make_unique<JobStore>(dir_);
    v1::Job job;
    job.set_id("j");
    job.set_state(v1::QUEUED);
    job.set_last_sequence(1);
    store_->CreateJob(job, {}, Event(1));
    record_ = job;
    MakeHub({});
  }
  void TearDown() override {
    hub_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  void MakeHub(EventHubOptions options) {
    hub_.reset();
    hub_ = std::make_unique<EventHub>(*store_, options);
  }
  v1::JobEvent Event(std::uint64_t sequence, v1::JobState state = v1::RUNNING) {
    v1::JobEvent event;
    event.set_job_id("j");
    event.set_sequence(sequence);
    event.mutable_state_change()->set_state(sequence == 1 ? v1::QUEUED : state);
    return event;
  }
  // Publishes like the runner; `durable` waits until it is stored.
  void Emit(std::uint64_t sequence, v1::JobState state = v1::RUNNING, bool durable = true) {
    record_.set_last_sequence(sequence);
    record_.set_state(state);
    const auto ticket = hub_->Publish(record_, {Event(sequence, state)}, nullptr, durable);
    if (durable) hub_->WaitStored("j", ticket);
  }
  v1::JobEvent Log(std::uint64_t sequence) {
    v1::JobEvent event;
    event.set_job_id("j");
    event.set_sequence(sequence);
    event.mutable_log()->set_text("step");
    return event;
  }
  // Reads until kEnd, waiting on wakes; returns the sequences in order.
  static std::vector<std::uint64_t> ReadAll(EventFeed& feed, Wakes& wakes) {
    std::vector<std::uint64_t> seen;
    for (;;) {
      int before;
      {
        std::lock_guard lock(wakes.mutex);
        before = wakes.count;
      }
      const auto next = feed.Next();
      if (next.status == EventFeed::Status::kEnd) return seen;
      if (next.status == EventFeed::Status::kEvent) {
        seen.push_back(next.event.sequence());
        continue;
      }
      if (!wakes.WaitAbove(before)) {
        ADD_FAILURE() << "no wake after sequence " << (seen.empty() ? 0 : seen.back());
        return seen;
      }
    }
  }

  std::filesystem::path dir_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<EventHub> hub_;
  v1::Job record_;
};

TEST_F(EventFeedTest, HistoryThenLiveWithoutGapsOrDuplicates) {
  Emit(2);
  Wakes wakes;
  auto feed = std::make_shared<EventFeed>(*store_, *hub_, "j", 1, [&] { wakes.Wake(); });
  feed->Start();
  EXPECT_EQ(feed->Next().event.sequence(), 1u);
  Emit(3);  // live, while history is still being read
  EXPECT_EQ(feed->Next().event.sequence(), 2u);
  EXPECT_EQ(feed->Next().event.sequence(), 3u);
  EXPECT_EQ(feed->Next().status, EventFeed::Status::kWait);
  Emit(4, v1::SUCCEEDED);
  ASSERT_TRUE(wakes.WaitAbove(0));
  const auto last = feed->Next();
  EXPECT_EQ(last.event.sequence(), 4u);
  EXPECT_EQ(feed->Next().status, EventFeed::Status::kEnd);
  feed->Stop();
  EXPECT_EQ(hub_->SubscriberCount(), 0u);
}

TEST_F(EventFeedTest, SlowConsumerKeepsABoundedBufferAndMissesNothing) {
  EventHubOptions hub_options;
  hub_options.ring_events = 4;
  MakeHub(hub_options);
  EventFeed::Options options;
  options.batch_size = 3;
  Wakes wakes;
  auto feed = std::make_shared<EventFeed>(*store_, *hub_, "j", 1, [&] { wakes.Wake(); }, options);
  feed->Start();
  for (std::uint64_t s = 2; s <= 50; ++s) Emit(s);
  Emit(51, v1::SUCCEEDED);
  EXPECT_LE(hub_->RingSize("j").first, 4u);
  std::uint64_t expected = 1;
  for (;;) {
    const auto next = feed->Next();
    if (next.status == EventFeed::Status::kEnd) break;
    ASSERT_EQ(next.status, EventFeed::Status::kEvent);
    EXPECT_EQ(next.event.sequence(), expected++);
    EXPECT_LE(feed->buffered(), 3u);
  }
  EXPECT_EQ(expected, 52u);
  feed->Stop();
}

TEST_F(EventFeedTest, ResumesFromASequenceAndEndsPastTheLastOfAFinishedJob) {
  for (std::uint64_t s = 2; s <= 5; ++s) Emit(s, s == 5 ? v1::FAILED : v1::RUNNING);
  auto tail = std::make_shared<EventFeed>(*store_, *hub_, "j", 4, [] {});
  tail->Start();
  EXPECT_EQ(tail->Next().event.sequence(), 4u);
  EXPECT_EQ(tail->Next().event.sequence(), 5u);
  EXPECT_EQ(tail->Next().status, EventFeed::Status::kEnd);
  tail->Stop();
  auto beyond = std::make_shared<EventFeed>(*store_, *hub_, "j", 9, [] {});
  beyond->Start();
  EXPECT_EQ(beyond->Next().status, EventFeed::Status::kEnd);
  beyond->Stop();
}

// Several watchers read while the job publishes fast, with a ring much
// smaller than the run: each crosses between store and ring many times and
// still sees every event exactly once, in order.
TEST_F(EventFeedTest, LiveHistoryBoundaryUnderConcurrentPublish) {
  EventHubOptions hub_options;
  hub_options.ring_events = 16;
  hub_options.writer.flush_interval = 1ms;
  hub_options.writer.batch_events = 8;
  MakeHub(hub_options);
  constexpr std::uint64_t kLast = 3000;
  constexpr int kWatchers = 3;
  std::vector<std::vector<std::uint64_t>> seen(kWatchers);
  std::vector<std::thread> watchers;
  for (int w = 0; w < kWatchers; ++w) {
    watchers.emplace_back([&, w] {
      Wakes wakes;
      EventFeed::Options options;
      options.batch_size = 5;
      // Watchers start at different points: from the start, mid-way, late.
      auto feed = std::make_shared<EventFeed>(*store_, *hub_, "j", 1 + w * 700,
                                              [&] { wakes.Wake(); }, options);
      feed->Start();
      seen[w] = ReadAll(*feed, wakes);
      feed->Stop();
    });
  }
  for (std::uint64_t s = 2; s < kLast; ++s) {
    record_.set_last_sequence(s);
    hub_->Publish(record_, {Log(s)}, nullptr, false);
  }
  Emit(kLast, v1::SUCCEEDED);
  for (auto& t : watchers) t.join();
  for (int w = 0; w < kWatchers; ++w) {
    const std::uint64_t first = 1 + w * 700;
    ASSERT_EQ(seen[w].size(), kLast - first + 1) << "watcher " << w;
    for (std::size_t i = 0; i < seen[w].size(); ++i) ASSERT_EQ(seen[w][i], first + i);
  }
}

// A watcher that never reads (a stuck client) neither slows the job's
// publishing nor makes anything grow beyond the ring; afterwards it reads
// all 100,000 events in order, from the store and the ring.
TEST_F(EventFeedTest, StuckWatcherDoesNotSlowThePublisher) {
  constexpr std::uint64_t kEvents = 100'000;
  const auto publish_loop = [&](const std::string& id) {
    v1::Job record;
    record.set_id(id);
    record.set_state(v1::RUNNING);
    const auto start = std::chrono::steady_clock::now();
    for (std::uint64_t s = 2; s <= kEvents; ++s) {
      record.set_last_sequence(s);
      v1::JobEvent event = Log(s);
      event.set_job_id(id);
      hub_->Publish(record, {std::move(event)}, nullptr, false);
    }
    const auto elapsed = std::chrono::steady_clock::now() - start;
    record.set_last_sequence(kEvents + 1);
    record.set_state(v1::SUCCEEDED);
    v1::JobEvent done;
    done.set_job_id(id);
    done.set_sequence(kEvents + 1);
    done.mutable_state_change()->set_state(v1::SUCCEEDED);
    hub_->WaitStored(id, hub_->Publish(record, {done}, nullptr, true));
    return elapsed;
  };
  v1::Job other;
  other.set_id("free");
  other.set_state(v1::QUEUED);
  other.set_last_sequence(1);
  v1::JobEvent first = Event(1);
  first.set_job_id("free");
  store_->CreateJob(other, {}, first);
  const auto without = publish_loop("free");

  Wakes wakes;
  auto stuck = std::make_shared<EventFeed>(*store_, *hub_, "j", 1, [&] { wakes.Wake(); });
  stuck->Start();
  EXPECT_EQ(stuck->Next().event.sequence(), 1u);
  EXPECT_EQ(stuck->Next().status, EventFeed::Status::kWait);  // then never read
  const auto with = publish_loop("j");
  const auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::printf("publish 100000 events: %.1f ms without a watcher, %.1f ms with a stuck one\n",
              ms(without), ms(with));
  EXPECT_LE(ms(with), 3 * ms(without) + 100);
  EXPECT_LE(stuck->buffered(), EventFeed::Options().batch_size);
  EXPECT_LE(hub_->RingSize("j").first, EventHubOptions().ring_events);
  EXPECT_LE(hub_->RingSize("j").second, EventHubOptions().ring_bytes);

  std::uint64_t expected = 2;
  for (;;) {
    const auto next = stuck->Next();
    if (next.status == EventFeed::Status::kEnd) break;
    ASSERT_EQ(next.status, EventFeed::Status::kEvent);
    ASSERT_EQ(next.event.sequence(), expected++);
  }
  EXPECT_EQ(expected, kEvents + 2);
  stuck->Stop();
}

// Stop() while the notifier is waking the feed: no wake after Stop()
// returns, and the captured state may be freed right after.
TEST_F(EventFeedTest, NoWakeAfterStopReturns) {
  EventHubOptions hub_options;
  hub_options.writer.flush_interval = 1ms;
  hub_options.writer.batch_events = 1;
  MakeHub(hub_options);
  std::atomic<bool> publishing{true};
  std::thread publisher([&] {
    std::uint64_t s = 1;
    while (publishing) {
      record_.set_last_sequence(++s);
      hub_->Publish(record_, {Log(s)}, nullptr, false);
      if (s % 64 == 0) std::this_thread::yield();
    }
  });
  for (int round = 0; round < 200; ++round) {
    auto stopped = std::make_shared<std::atomic<bool>>(false);
    auto late_calls = std::make_shared<std::atomic<int>>(0);
    auto state = std::make_unique<int>(round);  // freed right after Stop()
    int* raw = state.get();
    std::weak_ptr<EventFeed> weak;
    // Far ahead: every stored batch finds the feed waiting and wakes it.
    auto feed = std::make_shared<EventFeed>(*store_, *hub_, "j", 1'000'000'000'000, [=, &weak] {
      if (*stopped) ++*late_calls;
      volatile int touch = *raw;  // a use after free would show here
      (void)touch;
      if (auto f = weak.lock()) (void)f->Next();  // re-arms, as a reactor would
    });
    weak = feed;
    feed->Start();
    (void)feed->Next();
    std::this_thread::sleep_for(std::chrono::microseconds(round % 7 * 50));
    feed->Stop();
    stopped->store(true);
    state.reset();
    EXPECT_EQ(late_calls->load(), 0) << "round " << round;
    feed.reset();
  }
  publishing = false;
  publisher.join();
}

}  // namespace
}  // namespace railstab::jobs
