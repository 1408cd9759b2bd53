// Moved to the shared learners target; kept so that `#include <table_store.hpp>` still builds.
#pragma once

#include "qrecover_sim/table_store.hpp"
