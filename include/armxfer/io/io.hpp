#pragma once
/// @file
/// @brief The io layer: checksums, byte buffers, atomic writes, containers, CSV and JSON.
#include "armxfer/io/binary.hpp"
#include "armxfer/io/checksum.hpp"
#include "armxfer/io/csv.hpp"
#include "armxfer/io/json.hpp"
