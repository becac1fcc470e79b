// What the daemon benchmarks measure about a process and how they summarize
// it: CPU time and memory from /proc, the machine's load, percentiles and the
// least-squares slope of a time series. Shared by daemon_bench and
// viwid_soak so both report the same quantities the same way.
#pragma once

#include <sys/types.h>

#include <utility>
#include <vector>

namespace viwid::daemon::bench {

// utime + stime of a process, seconds (/proc/<pid>/stat fields 14 and 15).
double CpuSeconds(pid_t pid);

// VmRSS and VmHWM of a process, bytes (/proc/<pid>/status).
void Memory(pid_t pid, double* rss_bytes, double* hwm_bytes);

// The machine's 1-minute load average: latency depends on it (other work on
// the same cores delays every thread wake-up).
double LoadAverage();

// The q-quantile (0..1) of v by rank; NaN when v is empty.
double Percentile(std::vector<double> v, double q);

// Least-squares slope dy/dx of (x, y) points; NaN with fewer than 3 points.
double Slope(const std::vector<std::pair<double, double>>& xy);

}  // namespace viwid::daemon::bench
