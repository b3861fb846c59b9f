// Progress of long work on stderr, the same for every subcommand: a bar on a terminal (stage,
// done / total, rate, time left), plain lines in a log (stderr not a terminal: a line at each
// tenth and at the end), nothing when quiet. Our own, about 100 lines: Debian packages no C++
// progress-bar library (p-ranav/indicators and tqdm.cpp are not in Debian 12), and a bar needs
// no more than this.
#pragma once

#include <chrono>
#include <string>

namespace carmen::host {

enum class ProgressStyle { kNone, kLines, kBar };

/// kNone when quiet, else kBar if stderr is a terminal, kLines if not.
ProgressStyle progress_style(bool quiet);

/// One stage's progress. update() from one thread; finish() (or the destructor) ends the bar.
class ProgressBar {
 public:
  /// `stage` names the work ("simulate", "train"), `unit` what is counted ("frames").
  ProgressBar(std::string stage, std::string unit, long total, ProgressStyle style);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(long done);
  /// The last line: the count reached and the time taken (early stopping may end before total).
  void finish();

 private:
  std::string line(long done, bool final) const;
  double seconds() const;

  std::string stage_, unit_;
  long total_;
  ProgressStyle style_;
  std::chrono::steady_clock::time_point t0_;
  long done_ = 0;
  int tenths_printed_ = 0;
  double last_draw_s_ = -1.0;
  bool finished_ = false;
};

}  // namespace carmen::host
