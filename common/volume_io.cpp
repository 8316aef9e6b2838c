// Source-type names, conversion of source voxels into a Volume, and the
// load_volume dispatch by spec prefix or file extension.
#include "common/volume_io.hpp"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <new>
#include <sstream>

#include "common/volume_detail.hpp"

namespace voltune {

Result<SourceType> parse_source_type(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "uint8" || lower == "uchar" || lower == "u8") return SourceType::UInt8;
  if (lower == "uint16" || lower == "ushort" || lower == "u16") return SourceType::UInt16;
  if (lower == "int16" || lower == "short" || lower == "i16") return SourceType::Int16;
  if (lower == "float32" || lower == "float" || lower == "f32") return SourceType::Float32;
  return make_error("unknown voxel type '" + std::string(name) +
                    "' (expected uint8, uint16, int16 or float32)");
}

namespace {

template <class T>
void set_range(Volume& volume, const std::byte* bytes, std::size_t count) {
  T lo = std::numeric_limits<T>::max();
  T hi = std::numeric_limits<T>::lowest();
  for (std::size_t i = 0; i < count; ++i) {
    T v;
    std::memcpy(&v, bytes + i * sizeof(T), sizeof(T));  // the buffer need not be aligned for T
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  volume.value_min = static_cast<double>(lo);
  volume.value_max = static_cast<double>(hi);
}

Status check_finite(const std::byte* bytes, std::size_t count, const std::array<std::uint32_t, 3>& dims,
                    const std::string& what) {
  std::size_t bad = 0;
  std::size_t first = 0;
  for (std::size_t i = 0; i < count; ++i) {
    float v;
    std::memcpy(&v, bytes + i * sizeof(float), sizeof(float));
    if (!std::isfinite(v)) {
      if (bad == 0) first = i;
      ++bad;
    }
  }
  if (bad == 0) return ok_status();
  const std::size_t x = first % dims[0];
  const std::size_t y = first / dims[0] % dims[1];
  const std::size_t z = first / (std::size_t{dims[0]} * dims[1]);
  return make_error("'" + what + "': " + std::to_string(bad) + " of " + std::to_string(count) +
                    " voxels are NaN or Inf (first at voxel (" + std::to_string(x) + ", " +
                    std::to_string(y) + ", " + std::to_string(z) + "))");
}

// Voxel spacings far outside this range overflow or underflow the world-space
// arithmetic (extent, squared distances) in float32 on the GPU; real data sits
// many orders of magnitude inside it whatever the unit.
constexpr double kMinSpacing = 1e-9;
constexpr double kMaxSpacing = 1e9;

}  // namespace

Result<Volume> detail::volume_from_buffer(std::vector<std::byte>&& data, SourceType type,
                                          std::array<std::uint32_t, 3> dims, glm::dvec3 spacing,
                                          const std::string& what) {
  auto count = detail::checked_voxel_count(dims, what);
  if (!count) return count.error();
  for (int axis = 0; axis < 3; ++axis) {
    if (!std::isfinite(spacing[axis]) || !(spacing[axis] >= kMinSpacing) || !(spacing[axis] <= kMaxSpacing)) {
      std::ostringstream value;  // 1e+300, not 300 digits
      value << spacing[axis];
      return make_error("'" + what + "': voxel spacing must be finite, > 0 and in [1e-9, 1e9] (axis " +
                        std::to_string(axis) + " is " + value.str() + ")");
    }
  }
  const std::size_t n = *count;
  assert(data.size() == n * detail::source_type_size(type));
  Volume volume;
  volume.dims = dims;
  volume.spacing = spacing;
  volume.description = what;
  switch (type) {
    case SourceType::UInt8:
      volume.type = VoxelType::UInt8;
      set_range<std::uint8_t>(volume, data.data(), n);
      break;
    case SourceType::UInt16:
      volume.type = VoxelType::UInt16;
      set_range<std::uint16_t>(volume, data.data(), n);
      break;
    case SourceType::Int16:
      // Stored as s + 32768 so the GPU can sample it as UNORM; exact.
      set_range<std::int16_t>(volume, data.data(), n);
      for (std::size_t i = 0; i < n; ++i) {
        std::int16_t s;
        std::memcpy(&s, data.data() + 2 * i, 2);
        const auto u = static_cast<std::uint16_t>(s + 32768);
        std::memcpy(data.data() + 2 * i, &u, 2);
      }
      volume.type = VoxelType::UInt16;
      volume.source_offset = -32768.0;
      break;
    case SourceType::Float32: {
      auto finite = check_finite(data.data(), n, dims, what);
      if (!finite) return finite.error();
      volume.type = VoxelType::Float32;
      set_range<float>(volume, data.data(), n);
      break;
    }
  }
  volume.voxels = std::move(data);
  return volume;
}

Result<Volume> volume_from_source(const void* data, SourceType type,
                                  std::array<std::uint32_t, 3> dims, glm::dvec3 spacing,
                                  const std::string& what) {
  auto count = detail::checked_voxel_count(dims, what);
  if (!count) return count.error();
  const std::size_t bytes = *count * detail::source_type_size(type);
  std::vector<std::byte> copy(bytes);
  if (bytes > 0) std::memcpy(copy.data(), data, bytes);
  return detail::volume_from_buffer(std::move(copy), type, dims, spacing, what);
}

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// "word:..." with no such file on disk is a procedural spec (possibly an
// unknown one, which make_procedural_volume reports with the accepted forms).
bool looks_procedural(std::string_view spec) {
  const auto colon = spec.find(':');
  if (colon == std::string_view::npos || colon == 0) return false;
  for (std::size_t i = 0; i < colon; ++i) {
    if (!std::isalpha(static_cast<unsigned char>(spec[i]))) return false;
  }
  std::error_code ec;
  return !std::filesystem::exists(std::filesystem::path(std::string(spec)), ec);
}

// "PATH.vti#NAME" with no such file: PATH.vti and its array NAME.
bool split_vti_array(const std::string& spec, std::string& path, VtiOptions& vti) {
  const auto hash = spec.rfind('#');
  if (hash == std::string::npos || hash + 1 == spec.size()) return false;
  if (lower_extension(spec.substr(0, hash)) != ".vti") return false;
  std::error_code ec;
  if (std::filesystem::exists(std::filesystem::path(spec), ec)) return false;
  path = spec.substr(0, hash);
  vti.array = spec.substr(hash + 1);
  return true;
}

Result<Volume> load_file(const std::string& spec, const RawOptions& raw) {
  std::string path = spec;
  VtiOptions vti;
  const bool named_array = split_vti_array(spec, path, vti);
  const std::string ext = lower_extension(path);
  Result<Volume> result = [&]() -> Result<Volume> {
    if (ext == ".nrrd" || ext == ".nhdr") return load_nrrd(path);
    if (ext == ".mhd" || ext == ".mha") return load_metaimage(path);
    if (ext == ".vti") return load_vti(path, vti);
    return load_raw(path, raw);
  }();
  if (result) {
    result->description = std::filesystem::path(path).filename().string() + (named_array ? "#" + vti.array : "");
  }
  return result;
}

}  // namespace

std::string volume_spec_help() {
  return "ml:N | sphere:N | jet:WxHxD (procedural) | FILE.nrrd/.nhdr (NRRD) | FILE.mhd/.mha (MetaImage) | "
         "FILE.vti[#ARRAY] (VTK XML image data) | FILE.raw (with --raw-dims/--raw-type or a FILE.raw.json sidecar)";
}

Result<Volume> load_volume(std::string_view spec, const RawOptions& raw) {
  const std::string text(spec);
  try {
    if (looks_procedural(spec)) return make_procedural_volume(spec);
    if (text.empty()) return make_error("empty volume spec (expected ml:N, sphere:N, jet:WxHxD or a file)");
    return load_file(text, raw);
  } catch (const std::bad_alloc&) {
    // The loaders check sizes against the file before allocating, so this is
    // a file that is real but larger than the memory there is.
    return make_error("'" + text + "': out of memory while loading the volume");
  } catch (const std::exception& e) {
    // Last line of defence: no input may end the process (the loaders return
    // Errors for every bad file they know of; the probe tests assert that).
    return make_error("'" + text + "': cannot load the volume: " + e.what());
  }
}

}  // namespace voltune
