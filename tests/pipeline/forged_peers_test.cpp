// The work share against forged peers (docs/reliability.md): outputs of a worker nobody has seen
// announce itself do not make the real workers skip their work, and a forged heartbeat of a
// worker that never outputs holds its share of the work for --stall-after only.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "aben/dds/dds.hpp"
#include "component/status.hpp"
#include "pipeline_fixture.hpp"

namespace aben::pipeline_test {
namespace {

using namespace std::chrono_literals;

TEST_F(PipelineTest, ForgedOutputsDoNotMakeTheDecodersSkipTheirWork) {
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  Child& decoder = start_decoder("decoder#1");
  // Instructions for every request id of the coming run (ids are "<run>/<seq>"), from a
  // decoder that never announced itself, written before the run.
  const int n = 6;
  dds::Participant p;
  dds::Topic<msg::Instruction> topic(p);
  dds::Writer<msg::Instruction> forged(p, topic, dds::writer_qos(dds::topics::kInstruction), {partition_});
  ASSERT_TRUE(forged.wait_for_readers(2, 60s));  // the decoder's observer and metrics
  for (int i = 0; i < n; ++i) {
    msg::Instruction f;
    f.request_id = "honest/" + std::to_string(i);
    f.run_id = "honest";
    f.seq = static_cast<std::uint64_t>(i);
    f.text = "forged";
    f.worker_id = "decoder#forger";
    forged.write(f);
  }
  ASSERT_TRUE(forged.wait_for_acks(30s));
  Child& capture = start_capture("honest", "train", n, "encoder,decoder,metrics");
  ASSERT_EQ(capture.wait_for(120s), 0) << capture.describe();
  ASSERT_EQ(metrics.wait_for(120s), 0) << metrics.describe();
  EXPECT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
  const auto s = summary_fields(decoder.err(), "processed");
  EXPECT_EQ(s.at("processed"), std::to_string(n)) << decoder.err();  // none skipped
  EXPECT_EQ(s.at("foreign_outputs"), std::to_string(n)) << decoder.err();
}

TEST_F(PipelineTest, AForgedHeartbeatHoldsWorkOnlyForStallAfter) {
  Child& metrics = start_metrics();
  Child& encoder = start_encoder("encoder#1");
  // --stale-after 0: only the stall rule can take back what the ghost owns.
  Child& decoder = start_decoder("decoder#1", {"--stall-after", "2", "--stale-after", "0"});
  // Heartbeats of a decoder that says it runs but does nothing, for as long as the test runs.
  std::atomic<bool> done{false};
  std::thread ghost([&] {
    dds::Participant p;
    dds::Topic<msg::ComponentStatus> topic(p);
    dds::Writer<msg::ComponentStatus> w(p, topic, dds::writer_qos(dds::topics::kComponentStatus),
                                        {partition_});
    msg::ComponentStatus st;
    st.kind = msg::ComponentKind::kDecoder;
    st.instance_id = "decoder#ghost";
    st.host = "nowhere";
    st.state = msg::ComponentState::kRunning;
    while (!done) {
      st.status_time_ns = component::now_ns();
      w.write(st);
      std::this_thread::sleep_for(250ms);
    }
  });
  std::this_thread::sleep_for(1s);  // the decoder sees the ghost before the run
  const int n = 12;
  Child& capture = start_capture("ghosted", "train", n, "encoder,decoder,metrics");
  const auto capture_rc = capture.wait_for(120s);
  const auto metrics_rc = metrics.wait_for(60s);  // well before --stale-after's default (60 s) would act
  done = true;
  ghost.join();
  ASSERT_EQ(capture_rc, 0) << capture.describe();
  ASSERT_EQ(metrics_rc, 0) << metrics.describe();
  EXPECT_EQ(results("ghosted").size(), static_cast<std::size_t>(n));
  EXPECT_EQ(encoder.stop(), 0);
  ASSERT_EQ(decoder.stop(), 0);
  const auto s = summary_fields(decoder.err(), "processed");
  EXPECT_EQ(s.at("processed"), std::to_string(n)) << decoder.err();
  EXPECT_GT(std::stoi(s.at("claimed")), 0) << decoder.err();  // the ghost's share, taken back
}

}  // namespace
}  // namespace aben::pipeline_test
