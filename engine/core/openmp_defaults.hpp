#pragma once
// gmdem's binaries run several jobs (or a job beside a test runner) on few cores. OpenMP's default
// spin-waiting at barriers then steals the cores the other threads need and a 2-thread step can run 10x
// slower; passive waiting costs a few microseconds per barrier instead. Call first thing in main(), before
// any OpenMP call; an OMP_WAIT_POLICY the user set wins.
#include <cstdlib>

namespace gmdem {
inline void prefer_passive_openmp_wait() { setenv("OMP_WAIT_POLICY", "passive", /*overwrite=*/0); }
}  // namespace gmdem
