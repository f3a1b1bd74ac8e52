#pragma once
// The whole DDS layer of aben: RAII entities over the Cyclone DDS C API.
#include "aben/dds/convert.hpp"
#include "aben/dds/entity.hpp"
#include "aben/dds/error.hpp"
#include "aben/dds/participant.hpp"
#include "aben/dds/qos.hpp"
#include "aben/dds/reader.hpp"
#include "aben/dds/topic.hpp"
#include "aben/dds/topics.hpp"
#include "aben/dds/waitset.hpp"
#include "aben/dds/writer.hpp"
