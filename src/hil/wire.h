// RSHL v1.0, the UDP protocol between the simulator (master, S) and an
// actuator adapter (slave, A): constants, codes and the decoded form of every
// PDU (docs/hil.md, "Protocol"). Plain data, fixed capacity, no allocation:
// the real-time thread and the header-only adapter SDK both use it.
//
// This header, with crc32c.h, serial.h, codec.h, receiver.h and slave.h, is
// self-contained (the standard library and Boost.CRC only), so an adapter
// built on the SDK (src/hil/sdk/) needs nothing else of the project.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace railstab::hil {

inline constexpr std::uint32_t kMagic = 0x4C485352;  // bytes "RSHL"
inline constexpr std::uint8_t kVersionMajor = 1;
inline constexpr std::uint8_t kVersionMinor = 0;
inline constexpr std::size_t kHeaderLen = 64;
inline constexpr std::size_t kCrcLen = 4;
inline constexpr std::size_t kMinDatagram = kHeaderLen + kCrcLen;  // 68
// 576 (the IPv4 datagram every host accepts) - 60 (IP header) - 8 (UDP).
inline constexpr std::size_t kMaxDatagram = 508;
inline constexpr std::size_t kMaxPayload = kMaxDatagram - kMinDatagram;  // 440
inline constexpr int kMaxChannels = 8;
// With the PID in the adapter CONFIG carries 56 more bytes: 7 channels fit.
inline constexpr int kMaxChannelsWithAdapterPid = 7;
inline constexpr std::uint32_t kNoEchoSeq = 0xFFFFFFFF;
inline constexpr std::uint8_t kAnyState = 0xFF;
inline constexpr std::uint8_t kSimulatorState = 0xFF;  // S's sender_state
inline constexpr std::uint8_t kNoAdapterChannel = 0xFF;  // a position without hardware
inline constexpr std::size_t kRigIdLen = 32;
inline constexpr std::size_t kMaxErrorText = 200;

enum class PduType : std::uint8_t {
  kHello = 0x01,
  kHelloAck = 0x02,
  kConfig = 0x03,
  kAck = 0x04,
  kNack = 0x05,
  kStart = 0x06,
  kStop = 0x07,
  kBye = 0x08,
  kCmd = 0x10,
  kMeas = 0x11,
  kHeartbeat = 0x20,
  kStatus = 0x21,
  kStats = 0x22,
  kError = 0x30,
};

// Adapter states (8 of DCP's 19, merged). Forces are zero except in RUNNING
// and STOPPING. Only BYE (or a new HELLO once outputs are zero) leaves SAFE.
enum class State : std::uint8_t {
  kAlive = 0,
  kConfiguration = 1,
  kConfigured = 2,
  kReady = 3,
  kRunning = 4,
  kStopping = 5,
  kStopped = 6,
  kSafe = 7,
};
inline constexpr int kStateCount = 8;

// NACK and ERROR codes: DCP's numbers, then the project's own.
enum class ErrorCode : std::uint16_t {
  kNone = 0,
  kHeartbeatMissed = 0x1002,
  kPduNotAllowedInThisState = 0x1003,
  kInvalidLength = 0x2001,
  kInvalidMajorVersion = 0x2005,
  kInvalidPayload = 0x2009,
  kInvalidSequenceId = 0x2013,
  kLimitTrip = 0x5001,
  kWatchdog = 0x5002,
  kHwEstop = 0x5003,
  kRigIdMismatch = 0x5004,
  kNotReady = 0x5005,
  kConfigUnsupported = 0x5006,
};

// Header flags.
inline constexpr std::uint8_t kFlagAckReq = 1u << 0;
inline constexpr std::uint8_t kFlagRetransmit = 1u << 1;
inline constexpr std::uint8_t kFlagSafe = 1u << 2;  // the sender's demands are zero

// HELLO_ACK caps.
inline constexpr std::uint16_t kCapPidInAdapter = 1u << 0;
inline constexpr std::uint16_t kCapDirect = 1u << 1;
inline constexpr std::uint16_t kCapIntegral = 1u << 2;
inline constexpr std::uint16_t kCapPhaseLag = 1u << 3;
inline constexpr std::uint16_t kCapEmulator = 1u << 4;
inline constexpr std::uint16_t kCapClockPtp = 1u << 5;

// CMD flags.
inline constexpr std::uint8_t kCmdForcesEnabled = 1u << 0;  // clear: demand 0
inline constexpr std::uint8_t kCmdRamping = 1u << 1;         // informative

// adapter_flags (MEAS and STATUS).
inline constexpr std::uint16_t kAdapterReady = 1u << 0;
inline constexpr std::uint16_t kAdapterAmpEnabled = 1u << 1;
inline constexpr std::uint16_t kAdapterHwEstop = 1u << 2;
inline constexpr std::uint16_t kAdapterLimitTrip = 1u << 3;
inline constexpr std::uint16_t kAdapterCmdStale = 1u << 4;
inline constexpr std::uint16_t kAdapterTared = 1u << 5;
inline constexpr std::uint16_t kAdapterEmulated = 1u << 6;
inline constexpr std::uint16_t kAdapterClockPtp = 1u << 7;

// Per-channel MEAS status; bits 16-31 are the vendor's.
inline constexpr std::uint32_t kChActive = 1u << 0;
inline constexpr std::uint32_t kChForceClamped = 1u << 1;
inline constexpr std::uint32_t kChRateClamped = 1u << 2;
inline constexpr std::uint32_t kChStrokeWarn = 1u << 3;
inline constexpr std::uint32_t kChStrokeTrip = 1u << 4;
inline constexpr std::uint32_t kChSensorFault = 1u << 5;
inline constexpr std::uint32_t kChDriveFault = 1u << 6;

enum class InnerLoopCode : std::uint8_t { kDirect = 0, kIntegral = 1, kPhaseLag = 2, kRigDefault = 0xFF };
enum class Position : std::uint8_t { kB1Front = 0, kB1Rear = 1, kB2Front = 2, kB2Rear = 3 };
enum class ControllerLocation : std::uint8_t { kSimulator = 0, kAdapter = 1 };
enum class StopMode : std::uint8_t { kRamp = 0, kImmediate = 1 };
enum class StopReason : std::uint8_t { kEnd = 0, kCancel = 1, kEstop = 2, kFault = 3 };

// The 64-byte header. header_len and payload_len are set by the encoder and
// checked by the decoder; `payload_len` is kept for the receiver's use.
struct Header {
  std::uint8_t ver_major = kVersionMajor;
  std::uint8_t ver_minor = kVersionMinor;
  PduType type = PduType::kHeartbeat;
  std::uint8_t flags = 0;
  std::uint16_t payload_len = 0;
  std::uint32_t seq = 0;
  std::uint64_t session_id = 0;
  std::uint64_t cycle = 0;
  std::int64_t t_send_ns = 0;
  std::int64_t t_echo_ns = 0;
  std::int64_t t_hold_ns = 0;
  std::uint32_t echo_seq = kNoEchoSeq;
  std::uint8_t sender_state = kSimulatorState;
  std::uint8_t expected_state = kAnyState;
};

using RigId = std::array<char, kRigIdLen>;  // UTF-8, NUL-padded, maybe not NUL-terminated

inline RigId MakeRigId(std::string_view text) {
  RigId id{};
  for (std::size_t i = 0; i < id.size() && i < text.size(); ++i) id[i] = text[i];
  return id;
}
inline std::string_view RigIdText(const RigId& id) {
  std::size_t n = 0;
  while (n < id.size() && id[n] != '\0') ++n;
  return {id.data(), n};
}

struct Hello {
  std::uint8_t min_major = kVersionMajor;
  std::uint8_t max_major = kVersionMajor;
  std::uint32_t period_us = 1000;  // a proposal; CONFIG's is binding
  RigId expected_rig_id{};
};

struct RigChannelLimits {
  double force_max_N = 0;
  double stroke_max_m = 0;
};

struct HelloAck {
  RigId rig_id{};
  std::uint8_t n_ch = 0;
  std::uint16_t caps = 0;
  std::uint32_t min_period_us = 0;
  std::uint32_t inner_rate_hz = 0;
  std::array<RigChannelLimits, kMaxChannels> channels{};
};

struct ChannelConfig {
  std::uint8_t adapter_channel = 0;  // kNoAdapterChannel: no hardware at this position
  InnerLoopCode inner_loop = InnerLoopCode::kRigDefault;
  Position position = Position::kB1Front;
  double force_limit_N = 0;
  double rate_limit_N_s = 0;
  double stroke_trip_m = 0;
  double gain = 0;  // h_f, h_if or h_pl; NaN: the rig's default
  double omega1_rad_s = 0;
};

// SI gains of the adapter's PID (N/m, N s/m, N/(m s); N m/rad, ...).
struct AdapterPid {
  double kp_y = 0, ki_y = 0, kd_y = 0;
  double kp_psi = 0, ki_psi = 0, kd_psi = 0;
  double lever_arm_m = 0;
};

struct Config {
  std::uint32_t period_us = 1000;
  std::uint16_t adapter_watchdog_cycles = 20;
  ControllerLocation controller_location = ControllerLocation::kSimulator;
  std::uint8_t n_ch = 0;
  double ramp_out_s = 2;
  std::array<ChannelConfig, kMaxChannels> channels{};
  AdapterPid pid{};  // on the wire only with controller_location = ADAPTER
};

struct Ack {
  std::uint32_t acked_seq = 0;
};
struct Nack {
  std::uint32_t nacked_seq = 0;
  ErrorCode code = ErrorCode::kNone;
};
struct Start {
  std::uint64_t first_cycle = 0;
};
struct Stop {
  StopMode mode = StopMode::kRamp;
  StopReason reason = StopReason::kEnd;
};
struct Bye {};
struct Heartbeat {};

struct Cmd {
  std::uint8_t n_ch = 0;
  std::uint8_t flags = 0;
  std::array<double, 4> frame{};  // y_b1 m, psi_b1 rad, y_b2 m, psi_b2 rad
  std::array<double, kMaxChannels> demand{};  // F_c N, CONFIG order; NaN with the adapter PID
};

struct MeasChannel {
  double f_c = 0;  // as applied (after limits), or the adapter PID's output
  double f_t = 0;  // load cell
  double f_a = 0;  // coil; NaN if unknown
  double z = 0;    // stroke
  std::uint32_t status = 0;
};
struct Meas {
  std::uint8_t n_ch = 0;
  std::uint16_t adapter_flags = 0;
  std::uint32_t cmds_missed = 0;  // consecutive
  std::array<MeasChannel, kMaxChannels> channels{};
};

struct StatusChannel {
  double force_offset_N = 0;
  double stroke_m = 0;
};
// One entry per rig channel (HELLO_ACK's n_ch); the count is the payload's.
struct Status {
  State state = State::kAlive;
  std::uint16_t adapter_flags = 0;
  std::uint32_t fault_code = 0;
  std::uint8_t n_ch = 0;
  std::array<StatusChannel, kMaxChannels> channels{};
};

struct Stats {
  std::uint64_t cmd_rx = 0, cmd_lost = 0, cmd_dup = 0, cmd_reordered = 0, meas_tx = 0;
  std::uint64_t injected_drops = 0, injected_dups = 0, injected_reorders = 0;
};

struct Error {
  ErrorCode code = ErrorCode::kNone;
  std::uint16_t text_len = 0;
  std::array<char, kMaxErrorText> text{};
  std::string_view Text() const { return {text.data(), text_len}; }
};

inline Error MakeError(ErrorCode code, std::string_view text) {
  Error e;
  e.code = code;
  e.text_len = static_cast<std::uint16_t>(text.size() < kMaxErrorText ? text.size() : kMaxErrorText);
  for (std::size_t i = 0; i < e.text_len; ++i) e.text[i] = text[i];
  return e;
}

inline const char* StateName(State s) {
  switch (s) {
    case State::kAlive: return "ALIVE";
    case State::kConfiguration: return "CONFIGURATION";
    case State::kConfigured: return "CONFIGURED";
    case State::kReady: return "READY";
    case State::kRunning: return "RUNNING";
    case State::kStopping: return "STOPPING";
    case State::kStopped: return "STOPPED";
    case State::kSafe: return "SAFE";
  }
  return "UNKNOWN";
}

inline const char* ErrorCodeName(ErrorCode c) {
  switch (c) {
    case ErrorCode::kNone: return "NONE";
    case ErrorCode::kHeartbeatMissed: return "HEARTBEAT_MISSED";
    case ErrorCode::kPduNotAllowedInThisState: return "PDU_NOT_ALLOWED_IN_THIS_STATE";
    case ErrorCode::kInvalidLength: return "INVALID_LENGTH";
    case ErrorCode::kInvalidMajorVersion: return "INVALID_MAJOR_VERSION";
    case ErrorCode::kInvalidPayload: return "INVALID_PAYLOAD";
    case ErrorCode::kInvalidSequenceId: return "INVALID_SEQUENCE_ID";
    case ErrorCode::kLimitTrip: return "LIMIT_TRIP";
    case ErrorCode::kWatchdog: return "WATCHDOG";
    case ErrorCode::kHwEstop: return "HW_ESTOP";
    case ErrorCode::kRigIdMismatch: return "RIG_ID_MISMATCH";
    case ErrorCode::kNotReady: return "NOT_READY";
    case ErrorCode::kConfigUnsupported: return "CONFIG_UNSUPPORTED";
  }
  return "UNKNOWN";
}

inline const char* PduName(PduType t) {
  switch (t) {
    case PduType::kHello: return "HELLO";
    case PduType::kHelloAck: return "HELLO_ACK";
    case PduType::kConfig: return "CONFIG";
    case PduType::kAck: return "ACK";
    case PduType::kNack: return "NACK";
    case PduType::kStart: return "START";
    case PduType::kStop: return "STOP";
    case PduType::kBye: return "BYE";
    case PduType::kCmd: return "CMD";
    case PduType::kMeas: return "MEAS";
    case PduType::kHeartbeat: return "HEARTBEAT";
    case PduType::kStatus: return "STATUS";
    case PduType::kStats: return "STATS";
    case PduType::kError: return "ERROR";
  }
  return "UNKNOWN";
}

}  // namespace railstab::hil
