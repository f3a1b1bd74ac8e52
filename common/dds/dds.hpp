#pragma once
// The whole DDS layer of aben: RAII entities over the Cyclone DDS C API.
#include "dds/convert.hpp"
#include "dds/entity.hpp"
#include "dds/error.hpp"
#include "dds/participant.hpp"
#include "dds/qos.hpp"
#include "dds/reader.hpp"
#include "dds/topic.hpp"
#include "dds/topics.hpp"
#include "dds/waitset.hpp"
#include "dds/writer.hpp"
