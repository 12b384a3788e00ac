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

ProgressBar::ProgressBar(std::string label, double total, std::FILE* out)
    : ProgressBar(std::move(label), total, out, isTerminal(out)) {}

ProgressBar::ProgressBar(std::string label, double total, std::FILE* out, bool enabled)
    : label_(std::move(label)), total_(total), out_(out), enabled_(enabled && out != nullptr) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && lastDraw_ != std::chrono::steady_clock::time_point{}) finish();
}

std::string ProgressBar::render(std::string_view label, double done, double total, int width,
                                std::string_view note) {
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
  if (!note.empty()) line += fmt::format("  {}", note);
  return line;
}

void ProgressBar::update(double done, std::string_view note) {
  if (!enabled_ || finished_) return;
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (now - lastDraw_ < kRedrawEvery) return;
  lastDraw_ = now;
  draw(note);
}

void ProgressBar::finish(std::string_view note) {
  if (!enabled_ || finished_) return;
  finished_ = true;
  draw(note);
  std::fputc('\n', out_);
  std::fflush(out_);
}

void ProgressBar::draw(std::string_view note) {
  // \r back to the line start, \033[K clears what a longer previous line left.
  std::fprintf(out_, "\r%s\033[K", render(label_, done_, total_, 24, note).c_str());
  std::fflush(out_);
}

}  // namespace report
