#include "display/occupancy_grid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <thread>

namespace voltune {

namespace {

// Min and max over the voxels of every brick with a one-voxel margin, on the
// stored values (the normalising map is monotonic: scale >= 0).
template <class T>
void brick_ranges_of(const T* voxels, const std::array<std::uint32_t, 3>& dims, BrickRanges& out,
                     std::vector<double>& lo, std::vector<double>& hi) {
  const auto [nx, ny, nz] = out.bricks;
  const auto work = [&](std::uint32_t z_begin, std::uint32_t z_end) {
    for (std::uint32_t bz = z_begin; bz < z_end; ++bz) {
      for (std::uint32_t by = 0; by < ny; ++by) {
        for (std::uint32_t bx = 0; bx < nx; ++bx) {
          const auto range = [&](std::uint32_t b, std::uint32_t axis) {
            const std::int64_t first = std::int64_t{b} * kBrickSize - 1;
            const std::int64_t last = std::int64_t{b} * kBrickSize + kBrickSize + 1;
            return std::pair<std::uint32_t, std::uint32_t>{
                static_cast<std::uint32_t>(std::max<std::int64_t>(first, 0)),
                static_cast<std::uint32_t>(std::min<std::int64_t>(last, dims[axis] - 1))};
          };
          const auto [x0, x1] = range(bx, 0);
          const auto [y0, y1] = range(by, 1);
          const auto [z0, z1] = range(bz, 2);
          T mn = std::numeric_limits<T>::max(), mx = std::numeric_limits<T>::lowest();
          for (std::uint32_t z = z0; z <= z1; ++z) {
            for (std::uint32_t y = y0; y <= y1; ++y) {
              const T* row = voxels + (std::size_t{z} * dims[1] + y) * dims[0];
              for (std::uint32_t x = x0; x <= x1; ++x) {
                mn = std::min(mn, row[x]);
                mx = std::max(mx, row[x]);
              }
            }
          }
          const std::size_t i = (std::size_t{bz} * ny + by) * nx + bx;
          lo[i] = static_cast<double>(mn);
          hi[i] = static_cast<double>(mx);
        }
      }
    }
  };
  // Two halves in parallel: a large scan (jet 720x320x320) is a load-time cost.
  const std::uint32_t mid = nz / 2;
  std::thread other(work, mid, nz);
  work(0, mid);
  other.join();
}

}  // namespace

BrickRanges compute_brick_ranges(const Volume& volume, const std::vector<float>& normalised_floats) {
  BrickRanges r;
  for (int a = 0; a < 3; ++a) r.bricks[a] = (volume.dims[a] + kBrickSize - 1) / kBrickSize;
  const std::size_t n = std::size_t{r.bricks[0]} * r.bricks[1] * r.bricks[2];
  std::vector<double> lo(n), hi(n);
  double scale = 1.0, bias = 0.0;
  switch (volume.type) {
    case VoxelType::UInt8:
      brick_ranges_of(reinterpret_cast<const std::uint8_t*>(volume.voxels.data()), volume.dims, r, lo, hi);
      scale = volume.normalise_scale() / 255.0;
      bias = volume.normalise_bias();
      break;
    case VoxelType::UInt16:
      brick_ranges_of(reinterpret_cast<const std::uint16_t*>(volume.voxels.data()), volume.dims, r, lo, hi);
      scale = volume.normalise_scale() / 65535.0;
      bias = volume.normalise_bias();
      break;
    case VoxelType::Float32:
      brick_ranges_of(normalised_floats.data(), volume.dims, r, lo, hi);
      break;
  }
  r.min.resize(n);
  r.max.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    r.min[i] = static_cast<float>(std::clamp(lo[i] * scale + bias, 0.0, 1.0));
    r.max[i] = static_cast<float>(std::clamp(hi[i] * scale + bias, 0.0, 1.0));
  }
  return r;
}

std::vector<std::uint32_t> classify_bricks(const BrickRanges& ranges, const std::vector<glm::vec4>& table) {
  const std::size_t n = table.size();
  // visible[i]: entries before i with opacity > 0, so a range's count is one subtraction.
  std::vector<std::uint32_t> visible(n + 1, 0);
  for (std::size_t i = 0; i < n; ++i) visible[i + 1] = visible[i] + (table[i].a > 0.0f ? 1u : 0u);
  std::vector<std::uint32_t> occupied(ranges.count(), 1u);
  if (n == 0) return occupied;
  const double last = static_cast<double>(n - 1);
  for (std::size_t b = 0; b < ranges.count(); ++b) {
    // Entries the filtered lookup may touch, widened by one for float rounding.
    const auto lo = static_cast<std::int64_t>(std::floor(static_cast<double>(ranges.min[b]) * last)) - 1;
    const auto hi = static_cast<std::int64_t>(std::ceil(static_cast<double>(ranges.max[b]) * last)) + 1;
    const auto first = static_cast<std::size_t>(std::clamp<std::int64_t>(lo, 0, n - 1));
    const auto end = static_cast<std::size_t>(std::clamp<std::int64_t>(hi, 0, n - 1)) + 1;
    occupied[b] = visible[end] - visible[first] > 0 ? 1u : 0u;
  }
  return occupied;
}

std::vector<std::uint32_t> brick_distances(const std::vector<std::uint32_t>& occupied,
                                           const std::array<std::uint32_t, 3>& bricks) {
  const auto [nx, ny, nz] = bricks;
  std::vector<std::uint32_t> d(occupied.size());
  for (std::size_t i = 0; i < d.size(); ++i) d[i] = occupied[i] ? 0u : kNoOccupiedBrick;
  // Two-pass chamfer with the 3x3x3 mask: exact for the chessboard metric.
  const auto pass = [&](int dir) {
    const int n[3] = {static_cast<int>(nx), static_cast<int>(ny), static_cast<int>(nz)};
    for (int zi = 0; zi < n[2]; ++zi) {
      const int z = dir > 0 ? zi : n[2] - 1 - zi;
      for (int yi = 0; yi < n[1]; ++yi) {
        const int y = dir > 0 ? yi : n[1] - 1 - yi;
        for (int xi = 0; xi < n[0]; ++xi) {
          const int x = dir > 0 ? xi : n[0] - 1 - xi;
          const std::size_t i = (static_cast<std::size_t>(z) * ny + y) * nx + x;
          std::uint32_t best = d[i];
          // The 13 neighbours already visited in this pass's raster order.
          for (int dz = -1; dz <= 0; ++dz) {
            for (int dy = -1; dy <= 1; ++dy) {
              for (int dx = -1; dx <= 1; ++dx) {
                if (dz == 0 && (dy > 0 || (dy == 0 && dx >= 0))) continue;
                const int X = x + dx * dir, Y = y + dy * dir, Z = z + dz * dir;
                if (X < 0 || Y < 0 || Z < 0 || X >= n[0] || Y >= n[1] || Z >= n[2]) continue;
                const std::uint32_t o = d[(static_cast<std::size_t>(Z) * ny + Y) * nx + X];
                if (o != kNoOccupiedBrick) best = std::min(best, o + 1);
              }
            }
          }
          d[i] = best;
        }
      }
    }
  };
  pass(+1);
  pass(-1);
  return d;
}

}  // namespace voltune
