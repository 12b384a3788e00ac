#include "report/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace report {
namespace {
constexpr auto kRedrawEvery = std::chrono::milliseconds(100);

bool isTerminal(std::FILE* out) { return out != nullptr && ::isatty(::fileno(out)) == 1; }

std::string amount(double v) { return std::abs(v) < 100 ? fmt::format("{:.1f}", v) : fmt::format("{:.0f}", v); }
}  // namespace

ProgressBar::Mode ProgressBar::modeFor(std::FILE* out, bool log_when_not_a_terminal) {
  if (out == nullptr) return Mode::Off;
  return isTerminal(out) ? Mode::Terminal : log_when_not_a_terminal ? Mode::Log : Mode::Off;
}

ProgressBar::ProgressBar(std::string label, double total, std::FILE* out)
    : ProgressBar(std::move(label), total, out, modeFor(out, false)) {}

ProgressBar::ProgressBar(std::string label, double total, std::FILE* out, bool enabled)
    : ProgressBar(std::move(label), total, out, enabled ? Mode::Terminal : Mode::Off) {}

ProgressBar::ProgressBar(std::string label, double total, std::FILE* out, Mode mode)
    : label_(std::move(label)), total_(total), out_(out), mode_(out == nullptr ? Mode::Off : mode) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && (lastDraw_ != std::chrono::steady_clock::time_point{} || loggedTenths_ >= 0)) finish();
}

std::string ProgressBar::render(std::string_view label, double done, double total, int width,
                                std::string_view note, double eta_s) {
  std::string line(label);
  if (total > 0 && std::isfinite(done)) {
    const double f = std::clamp(done / total, 0.0, 1.0);
    const int filled = static_cast<int>(std::lround(f * width));
    line += " [" + std::string(static_cast<std::size_t>(filled), '#') +
            std::string(static_cast<std::size_t>(std::max(0, width - filled)), '.') + "] ";
    line += fmt::format("{:3.0f}% {}/{}", 100.0 * f, amount(done), amount(total));
  } else {
    line += " " + amount(done);
  }
  if (eta_s >= 0.0 && std::isfinite(eta_s)) line += fmt::format("  ETA {:.0f} s", eta_s);
  if (!note.empty()) line += fmt::format("  {}", note);
  return line;
}

void ProgressBar::update(double done, std::string_view note) {
  if (mode_ == Mode::Off || finished_) return;
  done_ = done;
  if (mode_ == Mode::Log) {
    const int tenths = total_ > 0 ? static_cast<int>(std::floor(10.0 * std::clamp(done / total_, 0.0, 1.0))) : 0;
    if (tenths > loggedTenths_) {
      loggedTenths_ = tenths;
      draw(note);
    }
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - lastDraw_ < kRedrawEvery) return;
  lastDraw_ = now;
  draw(note);
}

void ProgressBar::finish(std::string_view note) {
  if (mode_ == Mode::Off || finished_) return;
  finished_ = true;
  if (mode_ == Mode::Log) {
    if (loggedTenths_ < 10) done_ = std::max(done_, total_), draw(note);
    return;
  }
  draw(note);
  std::fputc('\n', out_);
  std::fflush(out_);
}

void ProgressBar::draw(std::string_view note) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const double f = total_ > 0 ? std::clamp(done_ / total_, 0.0, 1.0) : 0.0;
  const double eta = f > 0.0 && f < 1.0 ? elapsed * (1.0 - f) / f : -1.0;
  const std::string line = render(label_, done_, total_, 24, note, eta);
  if (mode_ == Mode::Log) {
    std::fprintf(out_, "%s\n", line.c_str());
  } else {
    // \r back to the line start, \033[K clears what a longer previous line left.
    std::fprintf(out_, "\r%s\033[K", line.c_str());
  }
  std::fflush(out_);
}

}  // namespace report
