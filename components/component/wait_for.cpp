#include "component/wait_for.hpp"

#include <map>
#include <sstream>
#include <stdexcept>

#include "component/status.hpp"

namespace aben::component {
namespace {

using Clock = std::chrono::steady_clock;

msg::ComponentKind kind_from_name(const std::string& name) {
  for (auto k : {msg::ComponentKind::kCapture, msg::ComponentKind::kEncoder, msg::ComponentKind::kDecoder,
                 msg::ComponentKind::kMetrics, msg::ComponentKind::kInspect, msg::ComponentKind::kDemo,
                 msg::ComponentKind::kGateway})
    if (msg::to_string(k) == name) return k;
  throw std::invalid_argument("--wait-for: unknown component kind '" + name +
                              "' (expected capture, encoder, decoder, metrics, gateway)");
}

}  // namespace

std::vector<WaitFor> parse_wait_for(const std::string& text) {
  std::vector<WaitFor> out;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ',');) {
    if (part.empty()) continue;
    WaitFor w;
    const auto eq = part.find('=');
    w.kind = part.substr(0, eq);
    (void)kind_from_name(w.kind);
    if (eq != std::string::npos) {
      try {
        w.count = std::stoi(part.substr(eq + 1));
      } catch (const std::exception&) {
        throw std::invalid_argument("--wait-for: bad count in '" + part + "'");
      }
      if (w.count < 1) throw std::invalid_argument("--wait-for: count must be >= 1 in '" + part + "'");
    }
    out.push_back(w);
  }
  return out;
}

bool wait_for_components(Node& node, const std::vector<WaitFor>& wanted, Clock::time_point deadline) {
  auto& part = node.participant();
  dds::Topic<msg::ComponentStatus> status_topic(part);
  dds::Reader<msg::ComponentStatus> status(part, status_topic, dds::reader_qos(dds::topics::kComponentStatus),
                                           node.partitions());
  dds::WaitSet ws(part);
  ws.attach(status.data_condition(), 1);
  node.attach_stop(ws, 2);
  std::map<std::string, msg::ComponentStatus> seen;
  auto satisfied = [&] {
    for (const auto& w : wanted) {
      int n = 0;
      for (const auto& [id, st] : seen)
        if (msg::to_string(st.kind) == w.kind && is_serving(st.state)) ++n;
      if (n < w.count) return false;
    }
    return true;
  };
  std::string listed;
  for (const auto& w : wanted) listed += w.kind + "=" + std::to_string(w.count) + " ";
  log::info("waiting for components: ", listed);
  const auto started = Clock::now();
  while (!satisfied()) {
    if (node.stop_requested()) return false;
    if (Clock::now() >= deadline)
      throw std::runtime_error(
          "the components asked for with --wait-for did not report running within " +
          std::to_string(std::chrono::duration_cast<std::chrono::seconds>(deadline - started).count()) +
          " s (partition '" + node.options().partition + "')");
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - Clock::now());
    ws.wait(std::min(node.heartbeat(), left));
    for (auto& st : status.take().samples) seen[st.instance_id] = st;
  }
  return true;
}

}  // namespace aben::component
