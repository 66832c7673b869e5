#pragma once
// Running pipeflow tradeoff's settings as ordinary jobs through the public contract, as any script
// could: each distinct scene submitted once (the server reuses the stored result of an identical scene,
// so running it again costs only the jobs not yet succeeded), every job polled until it has finished,
// and the collisions' run files fetched and read.
#include <cstddef>
#include <functional>
#include <vector>

#include "connection.h"
#include "tradeoff_study.h"

namespace pipeflow::client::tradeoff {

// Where the jobs are, after each poll.
struct Progress {
  std::size_t settings = 0;  // the reference included
  std::size_t jobs = 0;      // distinct jobs: settings share scenes (the skins share the collisions)
  std::size_t finished = 0;
  std::size_t running = 0;
};

// Runs every setting of settings() applied to `reference` over `seeds` seeds from the scene's seed (1
// when it has none), each with its two collision jobs, and returns what each measured, the reference
// first, for compare(). Polls each second and calls `progress` after each poll. Throws RpcError, or
// ClientError for a collision's run file without the velocities it should hold.
std::vector<Measured> run_settings(Connection& connection, const v1::Scene& reference, unsigned seeds,
                                   const std::function<void(const Progress&)>& progress);

}  // namespace pipeflow::client::tradeoff
