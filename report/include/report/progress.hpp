#pragma once
#include <chrono>
#include <cstdio>
#include <string>
#include <string_view>

namespace report {

/// A one-line progress bar on a terminal for long work (explore, bench, big loads):
///   explore [##########··········]  48% 72.0/150 s  ETA 80 s  coverage 61%
/// redrawn in place at most ten times a second so it never slows the work it reports on.
/// Where `out` is not a terminal it is silent (Mode::Off), or in Mode::Log writes a line as
/// each tenth of the total is passed (a log file gets ten lines, not a redrawn one).
class ProgressBar {
 public:
  enum class Mode { Off, Terminal, Log };
  /// Terminal where `out` is one, else Log (`nbv plan`'s stages) or Off.
  static Mode modeFor(std::FILE* out, bool log_when_not_a_terminal);
  ProgressBar(std::string label, double total, std::FILE* out, Mode mode);
  /// `total` is in the caller's unit (seconds, steps, bytes); <= 0 shows no fraction.
  ProgressBar(std::string label, double total, std::FILE* out = stderr);
  /// As above with the terminal check overridden (tests, or a caller that knows better).
  ProgressBar(std::string label, double total, std::FILE* out, bool enabled);
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;
  ~ProgressBar();

  /// The total, where it is known only once the work starts (tiles of a run).
  void setTotal(double total) { total_ = total; }
  /// Reports `done` out of total, with an optional note ("coverage 61%").
  void update(double done, std::string_view note = {});
  /// Draws the final state and ends the line; later updates are ignored.
  void finish(std::string_view note = {});

  bool enabled() const { return mode_ != Mode::Off; }

  /// The line for `done` of `total` in a bar `width` cells wide (no carriage return), with
  /// the time left where eta_s >= 0.
  static std::string render(std::string_view label, double done, double total, int width,
                            std::string_view note, double eta_s = -1.0);

 private:
  void draw(std::string_view note);

  std::string label_;
  double total_;
  double done_ = 0.0;
  std::FILE* out_;
  Mode mode_;
  bool finished_ = false;
  int loggedTenths_ = -1;  ///< Mode::Log: the tenths of the total written so far
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point lastDraw_{};
};

}  // namespace report
