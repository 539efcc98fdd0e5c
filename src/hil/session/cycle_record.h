// The per-cycle record of a HIL session (docs/hil.md, "Session results"):
// one fixed-size little-endian struct per cycle in cycles.bin, described by
// cycles.schema.json (CycleRecordSchemaJson), and the single-producer
// single-consumer ring the real-time thread writes them into.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace railstab::hil {

// Session state in a record.
enum class CycleState : std::uint8_t { kRunning = 0, kRampOut = 1, kSafe = 2 };

// rx flags of a record.
inline constexpr std::uint8_t kRxFresh = 1u << 0;     // a MEAS was accepted this cycle
inline constexpr std::uint8_t kRxMissed = 1u << 1;    // none: the last F_t held (or extrapolated)
inline constexpr std::uint8_t kRxLockstep = 1u << 2;  // waited for (LOCKSTEP)

struct PositionRecord {
  double f_c = 0;        // N, the demand computed for this position (sent in this cycle's CMD)
  double f_applied = 0;  // N, the force on the model over this cycle
  double f_t = 0;        // N, measured (HARDWARE) or emulated load-cell force; NaN otherwise
  double z = 0;          // m, stroke (NaN if unknown)
  std::uint32_t status = 0;  // MEAS channel status bits
  std::uint32_t reserved = 0;
};

struct CycleRecord {
  std::uint64_t k = 0;
  std::int64_t target_ns = 0;  // T_k
  std::int64_t wake_ns = 0;    // W_k
  std::int64_t done_ns = 0;    // D_k
  std::int64_t send_ns = 0;    // this cycle's CMD left (0: none sent); in the fault cycle, its zero CMD
  std::uint8_t overrun = 0;    // D_k > T_{k+1}
  std::uint8_t state = 0;      // CycleState
  std::uint8_t rx_flags = 0;
  std::uint8_t reserved = 0;
  std::uint32_t consecutive_overruns = 0;
  double excitation = 0;       // the ramp factor times amplitude_scale on the track, at t_k
  std::uint64_t meas_cycle = 0;  // MEAS.cycle of the F_t used
  std::int64_t meas_age = 0;     // k - meas_cycle (cycles)
  std::int64_t rtt_ns = 0;       // newest round-trip time
  double t = 0;                  // model time k P, s
  double y_b1 = 0, psi_b1 = 0, y_b2 = 0, psi_b2 = 0;  // m, rad at t_k
  double carbody_acc = 0;        // m/s^2, floor lateral acceleration above bogie 1 (VEHICLE)
  double carbody_acc_rear = 0;   // m/s^2, above bogie 2
  std::array<PositionRecord, 4> position{};
};
static_assert(std::is_trivially_copyable_v<CycleRecord>);
static_assert(sizeof(CycleRecord) == 296);

// The JSON schema of one record (field names, offsets, types, units).
std::string CycleRecordSchemaJson();

// Reads a cycles.bin; a trailing partial record (a kill mid-write) is
// dropped and reported through `partial_bytes`.
std::vector<CycleRecord> ReadCycleRecords(const std::string& path, std::size_t* partial_bytes = nullptr);

// Lock-free SPSC ring of records, capacity a power of two.
class RecordRing {
 public:
  explicit RecordRing(std::size_t min_capacity);
  // Producer (RT thread): false when full (the record is dropped, counted).
  bool Push(const CycleRecord& r) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= capacity_) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & mask_] = r;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  // Consumer: copies up to `max` records into `out`; returns how many.
  std::size_t Pop(CycleRecord* out, std::size_t max) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    std::size_t n = head - tail;
    if (n > max) n = max;
    for (std::size_t i = 0; i < n; ++i) out[i] = slots_[(tail + i) & mask_];
    tail_.store(tail + n, std::memory_order_release);
    return n;
  }
  std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  std::size_t capacity() const { return capacity_; }

 private:
  std::size_t capacity_, mask_;
  std::unique_ptr<CycleRecord[]> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace railstab::hil
