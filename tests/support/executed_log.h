// ExecutedLog: what a simulated machine executed, as its executed hook reports it (index and
// command), collected from the simulator's I/O thread and read from the test's.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "fdm/common/thread_annotations.h"
#include "fdm/hwlink/commands.h"

namespace fdm::test_support {

class ExecutedLog {
 public:
  void Add(uint64_t index, const hwlink::Command& c) EXCLUDES(mu_) {
    MutexLock lock(mu_);
    entries_.emplace_back(index, c);
  }
  std::vector<std::pair<uint64_t, hwlink::Command>> Get() EXCLUDES(mu_) {
    MutexLock lock(mu_);
    return entries_;
  }

 private:
  Mutex mu_;
  std::vector<std::pair<uint64_t, hwlink::Command>> entries_ GUARDED_BY(mu_);
};

}  // namespace fdm::test_support
