#include "display/gradient_volume.hpp"

#include <algorithm>
#include <array>
#include <type_traits>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

namespace voltune {

namespace {

// Runs body(z) for every slice, the slices split between two threads.
template <class Body>
void for_slices(std::uint32_t nz, const Body& body) {
  const auto work = [&](std::uint32_t z0, std::uint32_t z1) {
    for (std::uint32_t z = z0; z < z1; ++z) body(z);
  };
  std::thread other(work, nz / 2, nz);
  work(0, nz / 2);
  other.join();
}

template <class T>
struct Field {
  const T* voxels;
  std::array<std::uint32_t, 3> dims;
  double scale, bias;  // stored -> normalised (unclamped parts clamp below)

  double at(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const double s = static_cast<double>(voxels[(std::size_t{z} * dims[1] + y) * dims[0] + x]);
    return std::clamp(s * scale + bias, 0.0, 1.0);
  }
  // Central differences with clamped neighbours: what the on-the-fly
  // gradient reads at a voxel centre with clamp-to-edge addressing.
  std::array<double, 3> difference(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const auto up = [](std::uint32_t i, std::uint32_t n) { return std::min(i + 1, n - 1); };
    const auto down = [](std::uint32_t i) { return i == 0 ? 0u : i - 1; };
    return {at(up(x, dims[0]), y, z) - at(down(x), y, z), at(x, up(y, dims[1]), z) - at(x, down(y), z),
            at(x, y, up(z, dims[2])) - at(x, y, down(z))};
  }
};

template <class T, class Out>
void pack(const Field<T>& f, const T* stored, Out* out, double quantum, double zero, double max_abs) {
  const auto [nx, ny, nz] = f.dims;
  for_slices(nz, [&](std::uint32_t z) {
    for (std::uint32_t y = 0; y < ny; ++y) {
      for (std::uint32_t x = 0; x < nx; ++x) {
        const std::size_t i = (std::size_t{z} * ny + y) * nx + x;
        const auto d = f.difference(x, y, z);
        Out* texel = out + i * 4;
        for (int a = 0; a < 3; ++a) {
          if constexpr (std::is_floating_point_v<Out>) {
            texel[a] = static_cast<Out>(d[a]);
          } else {
            texel[a] = static_cast<Out>(std::lround(d[a] / max_abs * quantum + zero));
          }
        }
        texel[3] = static_cast<Out>(stored[i]);
      }
    }
  });
}

// A first pass for the quantisation range; pack() computes the differences
// again rather than holding them (12 bytes per voxel: 0.9 GB for the jet).
template <class T>
double largest_difference(const Field<T>& f) {
  std::vector<double> per_slice(f.dims[2], 0.0);
  for_slices(f.dims[2], [&](std::uint32_t z) {
    double m = 0.0;
    for (std::uint32_t y = 0; y < f.dims[1]; ++y) {
      for (std::uint32_t x = 0; x < f.dims[0]; ++x) {
        for (double d : f.difference(x, y, z)) m = std::max(m, std::abs(d));
      }
    }
    per_slice[z] = m;
  });
  const double m = *std::max_element(per_slice.begin(), per_slice.end());
  return m > 0.0 ? m : 1.0;  // constant volume: every difference is 0 anyway
}

}  // namespace

std::size_t packed_gradient_bytes(const Volume& volume) {
  const std::size_t per_channel = volume.type == VoxelType::UInt8 ? 1 : volume.type == VoxelType::UInt16 ? 2 : 4;
  return volume.voxel_count() * 4 * per_channel;
}

PackedGradients build_packed_gradients(const Volume& volume, const std::vector<float>& normalised_floats) {
  const auto start = std::chrono::steady_clock::now();
  PackedGradients g;
  g.texels.resize(packed_gradient_bytes(volume));
  switch (volume.type) {
    case VoxelType::UInt8: {
      const auto* v = reinterpret_cast<const std::uint8_t*>(volume.voxels.data());
      const Field<std::uint8_t> f{v, volume.dims, volume.normalise_scale() / 255.0, volume.normalise_bias()};
      const double m = largest_difference(f);
      // d -> round(d / m * 127) + 128 in [1, 255]; 128 is an exact 0.
      pack(f, v, reinterpret_cast<std::uint8_t*>(g.texels.data()), 127.0, 128.0, m);
      g.format = VK_FORMAT_R8G8B8A8_UNORM;
      g.scale = static_cast<float>(m * 255.0 / 127.0);
      g.bias = static_cast<float>(-m * 128.0 / 127.0);
      break;
    }
    case VoxelType::UInt16: {
      const auto* v = reinterpret_cast<const std::uint16_t*>(volume.voxels.data());
      const Field<std::uint16_t> f{v, volume.dims, volume.normalise_scale() / 65535.0, volume.normalise_bias()};
      const double m = largest_difference(f);
      pack(f, v, reinterpret_cast<std::uint16_t*>(g.texels.data()), 32767.0, 32768.0, m);
      g.format = VK_FORMAT_R16G16B16A16_UNORM;
      g.scale = static_cast<float>(m * 65535.0 / 32767.0);
      g.bias = static_cast<float>(-m * 32768.0 / 32767.0);
      break;
    }
    case VoxelType::Float32: {
      const Field<float> f{normalised_floats.data(), volume.dims, 1.0, 0.0};
      pack(f, normalised_floats.data(), reinterpret_cast<float*>(g.texels.data()), 1.0, 0.0, 1.0);
      g.format = VK_FORMAT_R32G32B32A32_SFLOAT;
      break;
    }
  }
  g.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return g;
}

}  // namespace voltune
