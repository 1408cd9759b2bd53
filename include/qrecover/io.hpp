// File I/O, opt-in: trained learners and table files (validated load, atomic save, compatibility
// checks), the store that owns a training program's table file, atomic file replacement and
// backups, the one-writer table lock, CRC-32, route files. Needs POSIX. The core
// (qrecover/qrecover.hpp) does not include it.
#pragma once

#include "qrecover/io/atomic_file.hpp"
#include "qrecover/io/crc32.hpp"
#include "qrecover/io/learner_file.hpp"
#include "qrecover/io/learner_store.hpp"
#include "qrecover/io/route_file.hpp"
#include "qrecover/io/table_file.hpp"
#include "qrecover/io/table_lock.hpp"
