// OMPL's log level is one process-wide setting (ompl::msg::setLogLevel), read
// unsynchronised by every OMPL log call. The planners quiet OMPL's INFO
// messages while they run; a plain save/set/restore per call is wrong with two
// planners in two threads (the first to finish restores INFO while the other
// still runs, and the writes race with OMPL's reads). This guard counts the
// planners running: the first one in saves the level and raises it to WARN,
// the last one out restores it, so the level is written only while no planner
// runs. (Internal to the library.)
#pragma once

#include <ompl/util/Console.h>

#include <mutex>

namespace ikswitch {

class QuietOmplLogs {
 public:
  QuietOmplLogs() {
    std::lock_guard<std::mutex> lock(mutex());
    if (count()++ == 0) {
      saved() = ompl::msg::getLogLevel();
      if (saved() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
    }
  }
  ~QuietOmplLogs() {
    std::lock_guard<std::mutex> lock(mutex());
    if (--count() == 0) ompl::msg::setLogLevel(saved());
  }
  QuietOmplLogs(const QuietOmplLogs&) = delete;
  QuietOmplLogs& operator=(const QuietOmplLogs&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& count() {
    static int n = 0;
    return n;
  }
  static ompl::msg::LogLevel& saved() {
    static ompl::msg::LogLevel level = ompl::msg::LOG_INFO;
    return level;
  }
};

}  // namespace ikswitch
