#pragma once
#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

namespace report {

/// A one-line progress bar on a terminal for long work (explore, bench, big loads):
///   explore [##########··········]  48% 72.0/150 s  coverage 61%
/// Silent when `out` is not a terminal (a log file or a pipe gets nothing), redrawn at most
/// ten times a second so it never slows the work it reports on.
class ProgressBar {
 public:
  /// `total` is in the caller's unit (seconds, steps, bytes); <= 0 shows no fraction.
  ProgressBar(std::string label, double total, std::FILE* out = stderr);
  /// As above with the terminal check overridden (tests, or a caller that knows better).
  ProgressBar(std::string label, double total, std::FILE* out, bool enabled);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  /// Reports `done` out of total, with an optional note ("coverage 61%").
  void update(double done, std::string_view note = {});
  /// Draws the final state and ends the line; later updates are ignored.
  void finish(std::string_view note = {});

  bool enabled() const { return enabled_; }

  /// The line for `done` of `total` in a bar `width` cells wide (no carriage return).
  static std::string render(std::string_view label, double done, double total, int width,
                            std::string_view note);

 private:
  void draw(std::string_view note);

  std::string label_;
  double total_;
  double done_ = 0.0;
  std::FILE* out_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point lastDraw_{};
};

}  // namespace report
