// Progress of a job on stderr: a redrawn bar on a terminal, plain lines
// (state changes and every 10 %) otherwise, so logs stay readable.
#pragma once

#include <string>

#include "railstab/v1/job_service.pb.h"

namespace railstab::client {

class ProgressDisplay {
 public:
  explicit ProgressDisplay(bool enabled);
  ~ProgressDisplay();
  void OnEvent(const v1::JobEvent& event);
  void Finish();

 private:
  void Line(const std::string& text);
  void DrawBar();

  bool enabled_;
  bool tty_;
  bool bar_drawn_ = false;
  std::string state_ = "QUEUED";
  double fraction_ = 0;
  double eta_s_ = 0;
  int last_decile_ = -1;
};

}  // namespace railstab::client
