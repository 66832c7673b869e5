#pragma once
// The cores this process may run on: its CPU affinity (what taskset, cgroups' cpusets and Slurm's
// --cpus-per-task leave it), not the machine's count.
#include <sched.h>

#include <algorithm>
#include <thread>

namespace pipeflow {

inline int usable_cores() {
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0) return CPU_COUNT(&set);
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace pipeflow
