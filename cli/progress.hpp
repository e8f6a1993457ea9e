#pragma once
// A progress line on stderr for work longer than a second; silent unless stderr is a terminal.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>

namespace raycode::cli {

class Progress {
 public:
  // total = 0: no known amount (elapsed time only); otherwise a bar, the steps done and the
  // time left at the pace so far. Draws from a background thread every 200 ms once a second has
  // passed; the line is cleared when the Progress ends.
  Progress(std::string label, uint64_t total = 0);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void advance(uint64_t n = 1) { done_ += n; }

 private:
  void draw(double seconds);
  void loop();

  std::string label_;
  uint64_t total_;
  std::atomic<uint64_t> done_{0};
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace raycode::cli
