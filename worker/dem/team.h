#pragma once
// The two ways the core's loops run: shared out among a team of OpenMP threads, which meet at a barrier
// after each loop, or on one thread with no OpenMP construct at all, so that a caller's own parallel
// region (one simulation per thread, say) never binds them. Internal to the core.
#include <cstddef>

namespace pipeflow::dem {

// body(chunk) for every chunk; a team shares the chunks out and waits for all of them at the end.
// Static: each thread takes one contiguous run of chunks, bodies near in space since they are sorted,
// with no shared counter to fight over (dynamic sharing, one atomic per chunk, ran two threads at
// 0.58 times one; static at 1.24, bench_core's threads case).
template <bool Team, class Body>
void for_each_chunk(std::size_t chunks, Body body) {
  if constexpr (Team) {
#pragma omp for schedule(static)
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) body(chunk);
  } else {
    for (std::size_t chunk = 0; chunk < chunks; ++chunk) body(chunk);
  }
}

// work() on one thread of the team while the others wait for it.
template <bool Team, class Work>
void on_one_thread(Work work) {
  if constexpr (Team) {
#pragma omp single
    work();
  } else {
    work();
  }
}

}  // namespace pipeflow::dem
