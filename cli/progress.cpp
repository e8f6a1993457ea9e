#include "progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace raycode::cli {

Progress::Progress(std::string label, uint64_t total)
    : label_(std::move(label)), total_(total), enabled_(isatty(STDERR_FILENO) == 1),
      start_(std::chrono::steady_clock::now()) {
  if (enabled_) thread_ = std::thread([this] { loop(); });
}

Progress::~Progress() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
  if (drawn_) std::fputs("\r\033[K", stderr);
}

void Progress::loop() {
  std::unique_lock lock(mutex_);
  while (!cv_.wait_for(lock, std::chrono::milliseconds(200), [this] { return stop_; })) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (s >= 1.0) draw(s);
  }
}

void Progress::draw(double seconds) {
  std::string line;
  if (total_ > 0) {
    const uint64_t done = std::min<uint64_t>(done_.load(), total_);
    const int width = 30, filled = int(width * done / total_);
    // The time left at the pace so far (the steps of a phase cost alike).
    const std::string left =
        done > 0 ? fmt::format(", {:.0f} s left", seconds * double(total_ - done) / double(done))
                 : std::string();
    line = fmt::format("\r{} [{}{}] {}/{} {:.1f} s{}", label_, std::string(filled, '='),
                       std::string(width - filled, ' '), done, total_, seconds, left);
  } else {
    line = fmt::format("\r{} ... {:.1f} s", label_, seconds);
  }
  std::fputs(line.c_str(), stderr);
  std::fputs("\033[K", stderr);
  std::fflush(stderr);
  drawn_ = true;
}

}  // namespace raycode::cli
