#pragma once
// Every domain message of aben (plain C++, no DDS types).
#include "aben/msg/component_status.hpp"
#include "aben/msg/encoded_features.hpp"
#include "aben/msg/fetch_query.hpp"
#include "aben/msg/grid_maps.hpp"
#include "aben/msg/instruction.hpp"
#include "aben/msg/metric_report.hpp"
#include "aben/msg/ros.hpp"
#include "aben/msg/run_control.hpp"
#include "aben/msg/run_id.hpp"
