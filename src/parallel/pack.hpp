#pragma once
// Packing particle columns into byte buffers (internal to src/parallel). A message for n
// particles holds the columns one after another, each as n consecutive entries, in the order
// of the column list; both ends use the same list from particles/store.hpp.

#include "particles/store.hpp"

#include <cstddef>
#include <cstring>
#include <span>

namespace tubebed::parallel::detail {

// Appends the listed particles' columns at `out`; returns the bytes written.
inline std::size_t packColumns(const particles::ParticleStore& store,
                               std::span<const particles::Column> columns,
                               std::span<const LocalIndex> which, std::byte* out) {
    std::byte* cursor = out;
    for (particles::Column column : columns) {
        const auto bytes = store.columnBytes(column);
        for (LocalIndex i : which) {
            std::memcpy(cursor, bytes.data + static_cast<std::size_t>(i) * bytes.bytes_per_particle,
                        bytes.bytes_per_particle);
            cursor += bytes.bytes_per_particle;
        }
    }
    return static_cast<std::size_t>(cursor - out);
}

// Writes `count` particles from `in` into store entries [first, first + count); returns the
// bytes read.
inline std::size_t unpackColumns(particles::ParticleStore& store,
                                 std::span<const particles::Column> columns, std::size_t first,
                                 std::size_t count, const std::byte* in) {
    const std::byte* cursor = in;
    for (particles::Column column : columns) {
        const auto bytes = store.columnBytes(column);
        const std::size_t length = count * bytes.bytes_per_particle;
        if (length > 0)
            std::memcpy(bytes.data + first * bytes.bytes_per_particle, cursor, length);
        cursor += length;
    }
    return static_cast<std::size_t>(cursor - in);
}

} // namespace tubebed::parallel::detail
