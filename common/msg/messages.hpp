#pragma once
// Every domain message of aben (plain C++, no DDS types).
#include "msg/component_status.hpp"
#include "msg/encoded_features.hpp"
#include "msg/fetch_query.hpp"
#include "msg/grid_maps.hpp"
#include "msg/instruction.hpp"
#include "msg/metric_report.hpp"
#include "msg/run_control.hpp"
