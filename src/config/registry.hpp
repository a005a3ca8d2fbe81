#pragma once
// Model names from the case file become enums through one NameRegistry per family
// (core/name_registry.hpp); the families the case file's own keys choose from live here.

#include "core/name_registry.hpp"

namespace tubebed::config {

enum class Partitioner { slab, metis };

const NameRegistry<Partitioner>& partitioners();

} // namespace tubebed::config
