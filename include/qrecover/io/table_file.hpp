// The whole table-file API: TableMeta, format_table / save_table, parse_table / load_table,
// require_compatible and compatibility_notes, copy_table. See docs/reliability.md.
#pragma once

#include "qrecover/io/table_compat.hpp"
#include "qrecover/io/table_copy.hpp"
#include "qrecover/io/table_meta.hpp"
#include "qrecover/io/table_reader.hpp"
#include "qrecover/io/table_writer.hpp"
