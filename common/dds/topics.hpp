#pragma once
// Every DDS topic name of aben, defined once. See docs/architecture.md, "Topics".
#include <string_view>

namespace aben::dds::topics {

inline constexpr std::string_view kFetchQuery = "aben/fetch_query";            // FetchQuery
inline constexpr std::string_view kEncodedFeatures = "aben/encoded_features";  // EncodedFeatures
inline constexpr std::string_view kInstruction = "aben/instruction";           // Instruction
inline constexpr std::string_view kMetricReport = "aben/metric_report";        // MetricReport
inline constexpr std::string_view kComponentStatus = "aben/component_status";  // ComponentStatus
inline constexpr std::string_view kRunControl = "aben/run_control";            // RunControl

}  // namespace aben::dds::topics
