#include "common/volume_detail.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>
#include <thread>
#include <vector>

#include "common/regular_file.hpp"
#include "common/volume_access.hpp"

namespace voltune::detail {

std::size_t source_type_size(SourceType type) {
  switch (type) {
    case SourceType::UInt8: return 1;
    case SourceType::UInt16: return 2;
    case SourceType::Int16: return 2;
    case SourceType::Float32: return 4;
  }
  return 1;
}

const char* to_string(SourceType type) {
  switch (type) {
    case SourceType::UInt8: return "uint8";
    case SourceType::UInt16: return "uint16";
    case SourceType::Int16: return "int16";
    case SourceType::Float32: return "float32";
  }
  return "?";
}

Result<std::size_t> checked_voxel_count(const std::array<std::uint32_t, 3>& dims,
                                        const std::string& what) {
  const auto dims_text = std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
                         std::to_string(dims[2]);
  if (dims[0] == 0 || dims[1] == 0 || dims[2] == 0) {
    return make_error("'" + what + "': dimensions " + dims_text + " must all be >= 1");
  }
  // Limit so that count * 4 bytes (float32) still fits in size_t.
  constexpr std::size_t limit = std::numeric_limits<std::size_t>::max() / 4;
  std::size_t count = dims[0];
  for (int axis = 1; axis < 3; ++axis) {
    if (count > limit / dims[axis]) {
      return make_error("'" + what + "': dimensions " + dims_text + " overflow the voxel count");
    }
    count *= dims[axis];
  }
  return count;
}

std::optional<std::uint64_t> checked_add(std::uint64_t a, std::uint64_t b) {
  if (a > std::numeric_limits<std::uint64_t>::max() - b) return std::nullopt;
  return a + b;
}

std::optional<std::uint64_t> checked_mul(std::uint64_t a, std::uint64_t b) {
  if (b != 0 && a > std::numeric_limits<std::uint64_t>::max() / b) return std::nullopt;
  return a * b;
}

Result<FilePtr> open_file(const std::string& path) {
  // Inside the wall's data folders (while a VolumeFileScope holds), checked
  // before the open: a file outside is never touched.
  if (auto s = check_volume_file(path); !s) return s.error();
  // Never blocks: a FIFO, device or directory is refused on the open descriptor.
  auto file = open_regular_file(path);
  if (!file) return file.error();
  return FilePtr(file->release());
}

Result<std::uint64_t> file_size(const std::string& path) {
  auto file = open_file(path);  // "No such file", a directory, a FIFO: each said so
  if (!file) return file.error();
  struct stat st {};
  if (fstat(fileno(file->get()), &st) != 0) return make_error("cannot read '" + path + "': " + std::strerror(errno));
  return static_cast<std::uint64_t>(st.st_size);
}

Status read_exact(const std::string& path, std::uint64_t offset, void* out, std::size_t size) {
  auto size_result = file_size(path);
  if (!size_result) return size_result.error();
  const std::uint64_t available = offset < *size_result ? *size_result - offset : 0;
  if (available < size) {
    return make_error("'" + path + "': truncated: expected " + std::to_string(size) +
                      " bytes, got " + std::to_string(available));
  }
  auto file = open_file(path);
  if (!file) return file.error();
  if (offset > static_cast<std::uint64_t>(std::numeric_limits<long>::max()) ||
      std::fseek(file->get(), static_cast<long>(offset), SEEK_SET) != 0) {
    return make_error("'" + path + "': cannot seek to byte " + std::to_string(offset));
  }
  const std::size_t got = size == 0 ? 0 : std::fread(out, 1, size, file->get());
  if (got != size) {
    return make_error("'" + path + "': truncated: expected " + std::to_string(size) +
                      " bytes, got " + std::to_string(got));
  }
  return ok_status();
}

void swap_bytes(void* data, std::size_t count, std::size_t element_size) {
  if (element_size < 2) return;
  auto* bytes = static_cast<unsigned char*>(data);
  for (std::size_t i = 0; i < count; ++i) {
    std::reverse(bytes + i * element_size, bytes + (i + 1) * element_size);
  }
}

bool needs_swap(bool file_big_endian) {
  return file_big_endian != (std::endian::native == std::endian::big);
}

void for_each_slice(std::uint32_t depth, unsigned threads,
                    const std::function<void(std::uint32_t)>& fn) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, depth);
  std::atomic<std::uint32_t> next{0};
  const auto work = [&] {
    for (std::uint32_t z = next++; z < depth; z = next++) fn(z);
  };
  std::vector<std::thread> pool;
  for (unsigned i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
}

}  // namespace voltune::detail
