#include "progress_display.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "output.h"

namespace railstab::client {

ProgressDisplay::ProgressDisplay(bool enabled, std::optional<int> generations)
    : enabled_(enabled), tty_(isatty(2) != 0), generations_(generations) {}

ProgressDisplay::~ProgressDisplay() { Finish(); }

void ProgressDisplay::Line(const std::string& text) {
  if (!enabled_) return;
  if (bar_drawn_) std::fputs("\r\033[K", stderr);
  bar_drawn_ = false;
  std::fprintf(stderr, "%s\n", text.c_str());
  if (tty_ && state_ == "RUNNING") DrawBar();
}

void ProgressDisplay::DrawBar() {
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(std::lround(fraction_ * kWidth));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  std::fprintf(stderr, "\r[%s] %3.0f%%  eta %.1f s ", bar.c_str(), fraction_ * 100, eta_s_);
  std::fflush(stderr);
  bar_drawn_ = true;
}

void ProgressDisplay::OnEvent(const v1::JobEvent& event) {
  if (!enabled_) return;
  if (event.has_state_change()) {
    state_ = v1::JobState_Name(event.state_change().state());
    const std::string& message = event.state_change().message();
    Line(fmt::format("job {}: {}{}{}", event.job_id(), state_, message.empty() ? "" : ": ",
                     message));
  } else if (event.has_pareto_front()) {
    // A line per generation on a terminal too: beside the bar it would not
    // fit a line, and the history of fronts is what one reads.
    generations_seen_ = true;
    Line(GenerationLine(event.pareto_front(), generations_));
  } else if (event.has_progress()) {
    fraction_ = event.progress().fraction();
    eta_s_ = event.progress().eta_s();
    if (tty_) {
      DrawBar();
    } else if (generations_seen_) {
      // each generation has had its line
    } else if (const int decile = static_cast<int>(fraction_ * 10); decile > last_decile_) {
      last_decile_ = decile;
      Line(fmt::format("progress {:.0f}% (eta {:.1f} s)", fraction_ * 100, eta_s_));
    }
  } else if (event.has_log()) {
    Line(fmt::format("{}: {}", event.log().level(), event.log().text()));
  }
}

void ProgressDisplay::Finish() {
  if (enabled_ && bar_drawn_) {
    std::fputs("\r\033[K", stderr);
    std::fflush(stderr);
    bar_drawn_ = false;
  }
}

}  // namespace railstab::client
