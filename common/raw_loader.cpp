// Headerless raw voxels: layout from RawOptions or a JSON sidecar PATH.json.
#include <algorithm>
#include <cmath>
#include <iterator>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/strict_json.hpp"
#include "common/volume_access.hpp"
#include "common/volume_detail.hpp"
#include "common/volume_io.hpp"

namespace voltune {

namespace {

struct RawLayout {
  std::array<std::uint32_t, 3> dims{};
  SourceType type = SourceType::UInt8;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  bool big_endian = false;
};

Result<RawLayout> parse_sidecar(const nlohmann::json& j, const std::string& where) {
  const auto fail = [&](const std::string& what) {
    return make_error("sidecar '" + where + "': " + what);
  };
  if (!j.is_object()) return fail("expected a JSON object");
  // A misspelt key ("spacings", "endianness") must not silently fall back to
  // a default. export-volume also writes the informational keys.
  constexpr std::string_view layout_keys[] = {"dims", "type", "spacing", "endian"};
  constexpr std::string_view info_keys[] = {"source", "description", "value_range", "data_range"};
  for (const auto& [key, value] : j.items()) {
    if (std::find(std::begin(layout_keys), std::end(layout_keys), key) != std::end(layout_keys)) continue;
    if (std::find(std::begin(info_keys), std::end(info_keys), key) == std::end(info_keys)) {
      return fail("unknown key \"" + key +
                  "\" (layout keys: dims, type, spacing, endian; informational: source, description, "
                  "value_range, data_range)");
    }
  }
  RawLayout layout;

  const auto dims = j.find("dims");
  if (dims == j.end() || !dims->is_array() || dims->size() != 3) {
    return fail("\"dims\" must be an array of 3 positive integers");
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& d = (*dims)[i];
    if (!d.is_number_integer() || d.get<std::int64_t>() < 1 ||
        d.get<std::int64_t>() > std::int64_t{0xffffffff}) {
      return fail("\"dims\" must be an array of 3 positive integers");
    }
    layout.dims[i] = d.get<std::uint32_t>();
  }

  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) {
    return fail("\"type\" must be one of \"uint8\", \"uint16\", \"int16\", \"float32\"");
  }
  auto parsed = parse_source_type(type->get<std::string>());
  if (!parsed) return fail(parsed.error().message);
  layout.type = *parsed;

  if (const auto spacing = j.find("spacing"); spacing != j.end()) {
    if (!spacing->is_array() || spacing->size() != 3) {
      return fail("\"spacing\" must be an array of 3 positive numbers");
    }
    for (std::size_t i = 0; i < 3; ++i) {
      const auto& s = (*spacing)[i];
      if (!s.is_number() || !(s.get<double>() > 0.0) || !std::isfinite(s.get<double>())) {
        return fail("\"spacing\" must be an array of 3 positive numbers");
      }
      layout.spacing[static_cast<glm::length_t>(i)] = s.get<double>();
    }
  }

  if (const auto endian = j.find("endian"); endian != j.end()) {
    if (!endian->is_string() || (*endian != "little" && *endian != "big")) {
      return fail("\"endian\" must be \"little\" or \"big\"");
    }
    layout.big_endian = *endian == "big";
  }
  return layout;
}

Result<RawLayout> read_sidecar(const std::string& path) {
  const std::string sidecar = path + ".json";
  if (path_missing(sidecar)) {
    return make_error("raw file '" + path +
                      "' has no layout: pass --raw-dims and --raw-type, or write the sidecar '" +
                      sidecar + "' ({\"dims\":[W,H,D], \"type\":\"uint16\"})");
  }
  // Inside the data folders too (a sidecar may be a link to anywhere).
  if (auto s = check_volume_file(sidecar); !s) return s.error();
  // A sidecar is a few lines; 1 MiB is generous.
  auto j = read_json_file(sidecar, JsonLimits{std::size_t{1} << 20, 16});
  if (!j) return make_error("sidecar " + j.error().message);
  return parse_sidecar(*j, sidecar);
}

std::string layout_text(const RawLayout& layout) {
  return std::to_string(layout.dims[0]) + "x" + std::to_string(layout.dims[1]) + "x" +
         std::to_string(layout.dims[2]) + " " + detail::to_string(layout.type);
}

Result<RawLayout> raw_layout(const std::string& path, const RawOptions& raw) {
  if (raw.dims && raw.type) {
    return RawLayout{*raw.dims, *raw.type, raw.spacing, raw.big_endian};
  }
  if (raw.dims || raw.type) {
    return make_error("raw file '" + path + "': pass both --raw-dims and --raw-type");
  }
  return read_sidecar(path);
}

}  // namespace

Result<Volume> load_raw(const std::string& path, const RawOptions& raw) {
  auto size = detail::file_size(path);  // first, so a missing file says so
  if (!size) return size.error();
  auto layout = raw_layout(path, raw);
  if (!layout) return layout.error();

  auto count = detail::checked_voxel_count(layout->dims, path);
  if (!count) return count.error();
  const std::size_t element = detail::source_type_size(layout->type);
  const std::size_t expected = *count * element;  // checked_voxel_count leaves room for 4 bytes a voxel
  if (auto s = check_volume_bytes(expected, path); !s) return s.error();
  // The layout must describe the file exactly, and that is checked before
  // allocating: a 1-byte file with huge dims is refused at once.
  if (*size > expected) {
    // More bytes than the layout describes almost always means wrong dims/type.
    return make_error("raw file '" + path + "' is larger than its layout: expected " +
                      std::to_string(expected) + " bytes, got " + std::to_string(*size));
  }
  if (*size < expected) {
    return make_error("'" + path + "': truncated: expected " + std::to_string(expected) + " bytes, got " +
                      std::to_string(*size) + " (layout " + layout_text(*layout) + ")");
  }
  std::vector<std::byte> bytes(expected);
  auto read = detail::read_exact(path, 0, bytes.data(), expected);
  if (!read) return read.error();
  if (detail::needs_swap(layout->big_endian)) detail::swap_bytes(bytes.data(), *count, element);
  return detail::volume_from_buffer(std::move(bytes), layout->type, layout->dims, layout->spacing, path);
}

}  // namespace voltune
