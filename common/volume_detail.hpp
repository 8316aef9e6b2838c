#pragma once
// Internal helpers shared by the volume loaders (not part of the public API):
// size checks, file access with errno-style messages, byte swapping.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "common/volume_io.hpp"

namespace voltune::detail {

std::size_t source_type_size(SourceType type);
const char* to_string(SourceType type);

// Number of voxels for `dims`; an Error naming `what` when a dimension is 0 or
// the byte count of the largest voxel type would overflow size_t.
Result<std::size_t> checked_voxel_count(const std::array<std::uint32_t, 3>& dims,
                                        const std::string& what);

// Overflow-checked byte arithmetic for sizes read from headers (nullopt on
// overflow): a header's numbers must never wrap a bounds check.
std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b);
std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b);

// Bytes of `file_size` from `offset` on (0 when offset is past the end).
inline std::uint64_t bytes_after(std::uint64_t file_size, std::uint64_t offset) {
  return offset < file_size ? file_size - offset : 0;
}

// volume_from_source for voxels already in a buffer of exactly count * size
// bytes: uint8, uint16 and float32 move into the Volume, int16 is shifted in
// place, so loading needs no second copy of the file's data.
Result<Volume> volume_from_buffer(std::vector<std::byte>&& data, SourceType type,
                                  std::array<std::uint32_t, 3> dims, glm::dvec3 spacing,
                                  const std::string& what);

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Opens for binary reading; on failure "cannot open 'PATH': <strerror>".
Result<FilePtr> open_file(const std::string& path);
// Size in bytes of a regular file; an error for a missing file ("cannot open
// 'PATH': No such file or directory"), directories, devices and the like.
Result<std::uint64_t> file_size(const std::string& path);
// Reads exactly `size` bytes at `offset`; a short file gives
// "'PATH': truncated: expected N bytes, got M".
Status read_exact(const std::string& path, std::uint64_t offset, void* out, std::size_t size);

// Reverses the byte order of `count` elements of `element_size` bytes each.
void swap_bytes(void* data, std::size_t count, std::size_t element_size);
// True when the file's byte order differs from the host's.
bool needs_swap(bool file_big_endian);

// Runs fn(z) for every z in [0, depth), spread over `threads` threads
// (0: one per core). Each z is visited exactly once.
void for_each_slice(std::uint32_t depth, unsigned threads,
                    const std::function<void(std::uint32_t)>& fn);

// The jet:WxHxD generator (jet_volume.cpp); dims are already validated.
Volume make_jet_volume(const std::array<std::uint32_t, 3>& dims, std::string_view spec,
                       unsigned threads);

}  // namespace voltune::detail
