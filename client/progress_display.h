// Progress of a job on stderr: a redrawn bar on a terminal, plain lines
// (state changes and every 10 %) otherwise, so logs stay readable. An
// optimisation prints a line per generation ("generation 37/100, 76000
// evaluations, front 412, hv 1.940e-04, 12.3 s") above the bar, and instead
// of the 10 % lines.
#pragma once

#include <optional>
#include <string>

#include "railstab/v1/job_service.pb.h"

namespace railstab::client {

class ProgressDisplay {
 public:
  // `generations`: what an optimisation asks for (RequestedGenerations), for
  // "generation 37/100"; nullopt when unknown or another kind.
  explicit ProgressDisplay(bool enabled, std::optional<int> generations = std::nullopt);
  ~ProgressDisplay();
  void OnEvent(const v1::JobEvent& event);
  void Finish();

 private:
  void Line(const std::string& text);
  void DrawBar();

  bool enabled_;
  bool tty_;
  std::optional<int> generations_;
  bool bar_drawn_ = false;
  std::string state_ = "QUEUED";
  double fraction_ = 0;
  double eta_s_ = 0;
  int last_decile_ = -1;
  bool generations_seen_ = false;  // an optimisation's pareto_front events arrived
};

}  // namespace railstab::client
