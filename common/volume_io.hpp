#pragma once
// Loading volumes: procedural specs and files. Every failure is an Error that
// names the input (spec or file) and what was wrong; nothing here throws for
// bad input.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>

#include "common/result.hpp"
#include "common/volume.hpp"

namespace voltune {

enum class SourceType : std::uint8_t { UInt8, UInt16, Int16, Float32 };
Result<SourceType> parse_source_type(std::string_view name);

// Options for headerless raw files (ignored for other formats). When `dims`
// and `type` are absent, a JSON sidecar FILE.json is read instead:
// {"dims":[W,H,D], "type":"uint16", "spacing":[1,1,2], "endian":"little"}.
struct RawOptions {
  std::optional<std::array<std::uint32_t, 3>> dims;
  std::optional<SourceType> type;
  glm::dvec3 spacing{1.0, 1.0, 1.0};
  bool big_endian = false;
};

// spec is one of
//   ml:N            Marschner-Lobb test signal on N^3 (fM = 6, alpha = 0.25), N in 2..1024
//   sphere:N        a radially falling ball on N^3, empty corners, N in 3..1024
//   jet:WxHxD       a turbulent round jet along x with empty surroundings,
//                   each size in 2..4096, at most 2^30 voxels
// Procedural volumes are uint8 with value range 0..255 (normalised = signal).
//   PATH.nrrd|.nhdr NRRD (raw/gzip, detached and multi-file data), via Teem
//   PATH.mhd|.mha   MetaImage (raw or zlib-compressed data)
//   PATH.vti        VTK XML image data (vtkXMLImageDataWriter): inline ASCII or
//                   base64, appended raw or base64, zlib blocks, UInt32/UInt64
//                   headers, either byte order, one Piece; the PointData array
//                   named by Scalars=, else the first one
//   PATH.vti#NAME   the same file's PointData array NAME (a file of that whole
//                   name, if there is one, is loaded instead)
//                   Single-component arrays only. Int8 becomes int16; wider
//                   integers the narrowest of uint8, uint16, int16 that holds
//                   their values, else float32; Float64 becomes float32.
//                   Spacing is kept; Origin and Direction are not (Volume has
//                   no origin: voxel centres sit at (i + 0.5) * spacing).
//   PATH (other)    raw voxels described by RawOptions or a sidecar PATH.json
// Float volumes with NaN or Inf voxels are rejected (the message gives the
// first bad voxel and the count). The result's dims are each >= 1.
Result<Volume> load_volume(std::string_view spec, const RawOptions& raw = {});

// The forms above in one line, for --help.
std::string volume_spec_help();

// Individual loaders, used by load_volume and tests.
// threads: worker threads for the slow generators (0: one per core); the
// result is the same for every thread count.
Result<Volume> make_procedural_volume(std::string_view spec, unsigned threads = 0);
Result<Volume> load_raw(const std::string& path, const RawOptions& raw);
Result<Volume> load_nrrd(const std::string& path);
Result<Volume> load_metaimage(const std::string& path);

// Options for .vti files: `array` names the PointData array to load (empty:
// the active scalars, else the first array).
struct VtiOptions {
  std::string array;
};
Result<Volume> load_vti(const std::string& path, const VtiOptions& options = {});

// Build a Volume from source voxels of any supported type (x fastest):
// converts int16 to offset uint16, computes value_min/value_max, rejects
// NaN/Inf. `what` names the input in error messages.
Result<Volume> volume_from_source(const void* data, SourceType type,
                                  std::array<std::uint32_t, 3> dims,
                                  glm::dvec3 spacing, const std::string& what);

}  // namespace voltune
