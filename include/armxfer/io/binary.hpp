#pragma once
/// @file
/// @brief Byte buffers, atomic file writes, and the versioned, checksummed armxfer container.
///
/// The parts, each described in its own header:
/// - io/binary/bytes.hpp: the byte encoding (`ByteWriter` / `ByteReader`, little-endian scalars,
///   strings, Eigen matrices, vectors, `Rng` states);
/// - io/binary/files.hpp: `write_file_atomic`, `read_file_bytes`, `read_text_file`, `IoError`;
/// - io/binary/container.hpp: the container file (magic, format version, kind, shape tag, payload,
///   CRC-32) and `save_container` / `load_container`.
#include "armxfer/io/binary/bytes.hpp"
#include "armxfer/io/binary/files.hpp"
#include "armxfer/io/binary/container.hpp"
