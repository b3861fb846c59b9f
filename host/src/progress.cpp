#include "carmen/host/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace carmen::host {

namespace {

constexpr int kBarWidth = 24;
constexpr double kRedrawSeconds = 0.1;  // a terminal is redrawn at most ten times a second

/// "42 s", "3 min 5 s", "1 h 2 min".
std::string duration(double s) {
  const long t = std::lround(std::max(s, 0.0));
  char buf[48];
  if (t < 60)
    std::snprintf(buf, sizeof buf, "%ld s", t);
  else if (t < 3600)
    std::snprintf(buf, sizeof buf, "%ld min %ld s", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%ld h %ld min", t / 3600, (t % 3600) / 60);
  return buf;
}

}  // namespace

ProgressStyle progress_style(bool quiet) {
  if (quiet) return ProgressStyle::kNone;
  return isatty(STDERR_FILENO) ? ProgressStyle::kBar : ProgressStyle::kLines;
}

ProgressBar::ProgressBar(std::string stage, std::string unit, long total, ProgressStyle style)
    : stage_(std::move(stage)),
      unit_(std::move(unit)),
      total_(std::max(total, 1L)),
      style_(style),
      t0_(std::chrono::steady_clock::now()) {}

ProgressBar::~ProgressBar() { finish(); }

double ProgressBar::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
}

std::string ProgressBar::line(long done, bool final) const {
  const double t = seconds();
  const double rate = static_cast<double>(done) / std::max(t, 1e-9);
  const double fraction = std::min(1.0, static_cast<double>(done) / static_cast<double>(total_));
  char buf[256];
  const char* rate_format = rate < 10 ? "%.1f" : "%.0f";
  char rate_text[32];
  std::snprintf(rate_text, sizeof rate_text, rate_format, rate);
  const std::string tail =
      final ? "in " + duration(t)
            : (done > 0 ? duration(static_cast<double>(total_ - done) / rate) + " left" : "");
  if (style_ == ProgressStyle::kBar) {
    const int filled = static_cast<int>(fraction * kBarWidth + 0.5);
    const std::string bar = std::string(filled, '#') + std::string(kBarWidth - filled, '.');
    std::snprintf(buf, sizeof buf, "\r%-10s [%s] %ld/%ld %s  %s %s/s  %s\033[K", stage_.c_str(),
                  bar.c_str(), done, total_, unit_.c_str(), rate_text, unit_.c_str(), tail.c_str());
  } else {
    std::snprintf(buf, sizeof buf, "%s: %ld/%ld %s (%3.0f%%), %s %s/s, %s\n", stage_.c_str(), done,
                  total_, unit_.c_str(), 100.0 * fraction, rate_text, unit_.c_str(), tail.c_str());
  }
  return buf;
}

void ProgressBar::update(long done) {
  done_ = done;
  if (style_ == ProgressStyle::kNone || finished_) return;
  if (style_ == ProgressStyle::kBar) {
    const double t = seconds();
    if (t - last_draw_s_ < kRedrawSeconds && done < total_) return;
    last_draw_s_ = t;
    std::fputs(line(done, false).c_str(), stderr);
    std::fflush(stderr);
    return;
  }
  const int tenths = static_cast<int>(10 * done / total_);
  if (tenths > tenths_printed_ && done < total_) {
    tenths_printed_ = tenths;
    std::fputs(line(done, false).c_str(), stderr);
  }
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  if (style_ == ProgressStyle::kNone) return;
  std::string last = line(done_, true);
  if (style_ == ProgressStyle::kBar) last += "\n";
  std::fputs(last.c_str(), stderr);
  std::fflush(stderr);
}

}  // namespace carmen::host
