#pragma once
// Waiting for the components a producer needs (aben-capture, aben-gateway): heartbeats of the
// kinds asked for with --wait-for, in a serving state.
#include <chrono>
#include <string>
#include <vector>

#include "component/node.hpp"

namespace aben::component {

// Heartbeats of these kinds (e.g. {"encoder", 2}) to wait for.
struct WaitFor {
  std::string kind;
  int count = 1;
};
// "encoder=2,decoder=1,metrics" -> [{encoder,2},{decoder,1},{metrics,1}]. Throws on a bad kind.
std::vector<WaitFor> parse_wait_for(const std::string& text);

// Blocks until the heartbeats show the components of `wanted` serving. Returns false when a
// stop was requested first; throws std::runtime_error at the deadline.
bool wait_for_components(Node& node, const std::vector<WaitFor>& wanted,
                         std::chrono::steady_clock::time_point deadline);

}  // namespace aben::component
