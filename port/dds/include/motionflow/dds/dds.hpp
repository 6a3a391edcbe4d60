// motionflow::dds - the Cyclone DDS transport of motionflow (port/ and apps/ only; the core
// never sees DDS). See docs/transport.md.
#pragma once

#include "motionflow/dds/convert.hpp"
#include "motionflow/dds/discovery.hpp"
#include "motionflow/dds/entities.hpp"
#include "motionflow/dds/loopback.hpp"
#include "motionflow/dds/qos.hpp"
#include "motionflow/dds/result.hpp"
#include "motionflow/dds/security.hpp"
#include "motionflow/dds/topics.hpp"
#include "motionflow/dds/types.hpp"
