#include "hil/session/cycle_record.h"

#include <cstring>
#include <fstream>

#include <fmt/format.h>

namespace railstab::hil {

namespace {

struct Field {
  std::string name;
  std::size_t offset;
  const char* type;
  const char* unit;
  const char* meaning;
};

std::vector<Field> Fields() {
  std::vector<Field> f = {
      {"k", offsetof(CycleRecord, k), "u64", "", "cycle"},
      {"target_ns", offsetof(CycleRecord, target_ns), "i64", "ns", "T_k, CLOCK_MONOTONIC"},
      {"wake_ns", offsetof(CycleRecord, wake_ns), "i64", "ns", "W_k"},
      {"done_ns", offsetof(CycleRecord, done_ns), "i64", "ns", "D_k"},
      {"send_ns", offsetof(CycleRecord, send_ns), "i64", "ns", "CMD sent (0: none)"},
      {"overrun", offsetof(CycleRecord, overrun), "u8", "", "D_k > T_{k+1}"},
      {"state", offsetof(CycleRecord, state), "u8", "", "0 RUNNING, 1 RAMP_OUT, 2 SAFE"},
      {"rx_flags", offsetof(CycleRecord, rx_flags), "u8", "", "b0 fresh MEAS, b1 missed, b2 lockstep wait"},
      {"consecutive_overruns", offsetof(CycleRecord, consecutive_overruns), "u32", "", ""},
      {"excitation", offsetof(CycleRecord, excitation), "f64", "", "track factor (ramp x amplitude_scale)"},
      {"meas_cycle", offsetof(CycleRecord, meas_cycle), "u64", "", "MEAS.cycle of the F_t used"},
      {"meas_age", offsetof(CycleRecord, meas_age), "i64", "cycles", "k - meas_cycle"},
      {"rtt_ns", offsetof(CycleRecord, rtt_ns), "i64", "ns", "newest round-trip time"},
      {"t", offsetof(CycleRecord, t), "f64", "s", "model time k P"},
      {"y_b1", offsetof(CycleRecord, y_b1), "f64", "m", "bogie 1 frame lateral at t_k"},
      {"psi_b1", offsetof(CycleRecord, psi_b1), "f64", "rad", "bogie 1 frame yaw"},
      {"y_b2", offsetof(CycleRecord, y_b2), "f64", "m", "bogie 2 frame lateral"},
      {"psi_b2", offsetof(CycleRecord, psi_b2), "f64", "rad", "bogie 2 frame yaw"},
      {"carbody_acc", offsetof(CycleRecord, carbody_acc), "f64", "m/s^2", "floor lateral acceleration over bogie 1"},
      {"carbody_acc_rear", offsetof(CycleRecord, carbody_acc_rear), "f64", "m/s^2",
       "floor lateral acceleration over bogie 2"},
  };
  const char* names[] = {"B1_FRONT", "B1_REAR", "B2_FRONT", "B2_REAR"};
  for (int p = 0; p < 4; ++p) {
    const std::size_t base = offsetof(CycleRecord, position) + p * sizeof(PositionRecord);
    f.push_back({fmt::format("{}.f_c", names[p]), base + offsetof(PositionRecord, f_c), "f64", "N", "demand"});
    f.push_back({fmt::format("{}.f_applied", names[p]), base + offsetof(PositionRecord, f_applied), "f64", "N",
                 "force on the model"});
    f.push_back({fmt::format("{}.f_t", names[p]), base + offsetof(PositionRecord, f_t), "f64", "N",
                 "measured force"});
    f.push_back({fmt::format("{}.z", names[p]), base + offsetof(PositionRecord, z), "f64", "m", "stroke"});
    f.push_back({fmt::format("{}.status", names[p]), base + offsetof(PositionRecord, status), "u32", "",
                 "MEAS channel status bits"});
  }
  return f;
}

}  // namespace

std::string CycleRecordSchemaJson() {
  std::string out = fmt::format(
      "{{\n  \"format\": \"railstab cycles.bin\",\n  \"version\": 1,\n  \"byte_order\": \"little\",\n"
      "  \"record_size\": {},\n  \"fields\": [\n",
      sizeof(CycleRecord));
  const auto fields = Fields();
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const Field& f = fields[i];
    out += fmt::format("    {{\"name\": \"{}\", \"offset\": {}, \"type\": \"{}\", \"unit\": \"{}\", \"meaning\": \"{}\"}}{}\n",
                       f.name, f.offset, f.type, f.unit, f.meaning, i + 1 < fields.size() ? "," : "");
  }
  out += "  ]\n}\n";
  return out;
}

std::vector<CycleRecord> ReadCycleRecords(const std::string& path, std::size_t* partial_bytes) {
  std::ifstream in(path, std::ios::binary);
  std::vector<CycleRecord> records;
  CycleRecord r;
  while (in.read(reinterpret_cast<char*>(&r), sizeof r)) records.push_back(r);
  if (partial_bytes) *partial_bytes = static_cast<std::size_t>(in.gcount());
  return records;
}

RecordRing::RecordRing(std::size_t min_capacity) {
  capacity_ = 1;
  while (capacity_ < min_capacity) capacity_ <<= 1;
  mask_ = capacity_ - 1;
  slots_ = std::make_unique<CycleRecord[]>(capacity_);
}

}  // namespace railstab::hil
